// The strict LCM log reader (bus/lcm_log.hpp) on logs LCM itself writes and on damaged ones,
// and the checks of the servo's status and calibration messages.
#include <gtest/gtest.h>

#include <lcm/lcm-cpp.hpp>

#include <cmath>

#include "support/run_command.hpp"
#include "vine/bus/lcm_log.hpp"
#include "vine/bus/typed_channel.hpp"
#include "vine/demand.hpp"

namespace vine::bus {
namespace {

std::string lcmWrittenLog(const std::string& dir) {
  const std::string path = dir + "/lcm.lcmlog";
  lcm::LogFile log(path, "w");
  for (int k = 0; k < 3; ++k) {
    std::vector<std::uint8_t> data(static_cast<std::size_t>(10 * k), static_cast<std::uint8_t>(k));
    lcm::LogEvent e;
    e.eventnum = k;
    e.timestamp = 1000 + k;
    e.channel = "CHANNEL_" + std::to_string(k);
    e.datalen = static_cast<int32_t>(data.size());
    e.data = data.data();
    log.writeEvent(&e);
  }
  return path;
}

TEST(LcmLogReader, ReadsWhatLcmWrites) {
  const std::string path = lcmWrittenLog(testing::makeTemporaryDirectory("log_ok"));
  LcmLogReader reader(path);
  LogEvent e;
  std::uint64_t expected_offset = 0;
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(reader.next(e, [k](const std::string&) { return k != 1; })) << k;
    EXPECT_EQ(e.event_number, k);
    EXPECT_EQ(e.utime, 1000 + k);
    EXPECT_EQ(e.channel, "CHANNEL_" + std::to_string(k));
    EXPECT_EQ(e.data.size(), k == 1 ? 0u : static_cast<std::size_t>(10 * k));  // event 1 skipped
    EXPECT_EQ(e.offset, expected_offset);
    expected_offset += 28 + e.channel.size() + 10 * k;
  }
  EXPECT_FALSE(reader.next(e));
  EXPECT_FALSE(reader.defect());
}

TEST(LcmLogReader, StopsAtTheFirstDefectWithItsOffset) {
  const std::string dir = testing::makeTemporaryDirectory("log_bad");
  const std::string good = testing::readFile(lcmWrittenLog(dir));
  const std::uint64_t second = 28 + 9;  // the first event: header, "CHANNEL_0", no data
  const auto defectOf = [&](const std::string& bytes) {
    testing::writeFile(dir + "/bad.lcmlog", bytes);
    LcmLogReader reader(dir + "/bad.lcmlog");
    LogEvent e;
    int events = 0;
    while (reader.next(e)) ++events;
    EXPECT_EQ(events, 1);
    return reader.defect().value_or(LogDefect{0, "none"});
  };
  std::string bad = good;
  bad[second] = 0;
  EXPECT_EQ(defectOf(bad).offset, second);
  EXPECT_NE(defectOf(bad).what.find("sync word"), std::string::npos);
  bad = good;
  bad[second + 20] = '\x7f';  // channel length 2^31-ish
  EXPECT_NE(defectOf(bad).what.find("channel name length"), std::string::npos);
  bad = good;
  bad[second + 24] = '\x80';  // negative data length
  EXPECT_NE(defectOf(bad).what.find("data length"), std::string::npos);
  EXPECT_FALSE(defectOf(bad).truncated_tail);  // corruption inside the file
  // The end of the file inside the last event: a cut tail (the writer stopped mid-event).
  for (const std::uint64_t cut : {second + 2, second + 10, second + 40}) {
    const LogDefect tail = defectOf(good.substr(0, cut));
    EXPECT_TRUE(tail.truncated_tail) << cut;
    EXPECT_EQ(tail.offset, second) << cut;
    EXPECT_NE(tail.what.find("truncated last event"), std::string::npos) << tail.what;
  }
  bad = good.substr(0, second + 10);
  bad[second] = 'X';  // a cut header that does not start with the sync word: corrupt, not cut
  EXPECT_FALSE(defectOf(bad).truncated_tail);
  EXPECT_EQ(describeDefect("x.lcmlog", LogDefect{17, "bad sync word"}), "x.lcmlog: byte 17: bad sync word");
  EXPECT_THROW(LcmLogReader reader("/no/such/log"), InvalidInput);
  EXPECT_THROW(LcmLogReader reader(dir), InvalidInput);  // a folder
}

TEST(MessageChecks, ServoStatusAndCalibrationFieldsAreChecked) {
  vine_lcm::servo_status_t s{};
  EXPECT_TRUE(isWellFormed(s));
  s.operator_command = 9;
  EXPECT_FALSE(isWellFormed(s));
  s.operator_command = vine_lcm::servo_status_t::OPERATOR_RECALIBRATE;
  s.kp_per_s = std::nan("");
  EXPECT_FALSE(isWellFormed(s));
  s.kp_per_s = 4.0;
  s.designations_received = -1;
  EXPECT_FALSE(isWellFormed(s));
  s.designations_received = 2;
  s.state = 6;  // STATE_MANUAL: known
  EXPECT_TRUE(isWellFormed(s));
  s.state = 10;  // past STATE_SEARCHING (9): unknown
  EXPECT_FALSE(isWellFormed(s));
  vine_lcm::jacobian_calibration_t c{};
  EXPECT_TRUE(isWellFormed(c));
  c.s0[1] = HUGE_VAL;
  EXPECT_FALSE(isWellFormed(c));
  c.s0[1] = 0.0;
  c.strokes_per_spam = -2;
  EXPECT_FALSE(isWellFormed(c));
}

}  // namespace
}  // namespace vine::bus
