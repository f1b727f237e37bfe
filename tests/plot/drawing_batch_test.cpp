// plot::DrawingBatch: the figures saved while a batch is open are drawn together, by one run
// of vine_tools.figures, when it draws; without a batch each is drawn as it is saved.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <stdexcept>

#include "vine/plot/figure.hpp"

namespace vine::plot {
namespace {

namespace fs = std::filesystem;

void saveLine(const fs::path& png) {
  Figure figure(1, 1, 400, 300);
  figure.panel(0, 0, "a line", "x", "y").line({0.0, 1.0, 2.0}, {0.0, 1.0, 4.0}, {"y = x^2", 0});
  figure.save(png.string());
}

class DrawingBatchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("vine_drawing_batch_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(DrawingBatchTest, DrawsTheQueuedFiguresTogetherWhenAsked) {
  DrawingBatch batch;
  saveLine(dir_ / "first.png");
  saveLine(dir_ / "second.png");
  EXPECT_TRUE(fs::exists(dir_ / "first.json"));
  EXPECT_FALSE(fs::exists(dir_ / "first.png"));  // queued, not drawn
  batch.draw();
  for (const char* stem : {"first", "second"}) {
    EXPECT_GT(fs::file_size(dir_ / (std::string(stem) + ".png")), 1000u) << stem;
    EXPECT_TRUE(fs::exists(dir_ / (std::string(stem) + ".pdf"))) << stem;
  }
}

TEST_F(DrawingBatchTest, WithoutABatchAFigureIsDrawnWhenSaved) {
  ASSERT_EQ(DrawingBatch::current(), nullptr);
  saveLine(dir_ / "alone.png");
  EXPECT_TRUE(fs::exists(dir_ / "alone.png"));
}

TEST_F(DrawingBatchTest, ABatchLeftByAnExceptionDrawsNothing) {
  try {
    DrawingBatch batch;
    saveLine(dir_ / "failed.png");
    throw std::runtime_error("the command failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_FALSE(fs::exists(dir_ / "failed.png"));
  EXPECT_EQ(DrawingBatch::current(), nullptr);
}

}  // namespace
}  // namespace vine::plot
