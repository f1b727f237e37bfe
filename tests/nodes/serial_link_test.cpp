// The valve board's serial link (docs/valve_board_protocol.md): the frame codec both ends
// share, the link budget the host checks at start, the board's firmware logic (the same C
// code as on the AVR) with its own watchdog, the link at its configured line rate, and a
// link whose reader stops: vine-valves must not spin, must report the stall and vent, and
// must exit within 100 ms of SIGTERM.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

#include "support/fake_pneumatics.hpp"
#include "support/run_command.hpp"
#include "valve_board.h"
#include "vine/bus/typed_channel.hpp"
#include "vine/demand.hpp"
#include "vine/nodes/serial_valve_backend.hpp"
#include "vine/nodes/valve_controller.hpp"

namespace vine::nodes {
namespace {

using Clock = std::chrono::steady_clock;

// vine-valves from this build, or from VINE_TEST_BIN_DIR (to run these tests against
// another build, e.g. the code before this test existed).
std::string vineValves() {
  const char* dir = std::getenv("VINE_TEST_BIN_DIR");
  return std::string(dir ? dir : VINE_BIN_DIR) + "/vine-valves";
}

// Feeds `bytes` to a receiver; returns the results of the frames that ended.
std::vector<int> pushAll(vb_rx& rx, const std::vector<std::uint8_t>& bytes) {
  std::vector<int> results;
  for (std::uint8_t b : bytes) {
    const int r = vb_rx_push(&rx, b);
    if (r != 0) results.push_back(r);
  }
  return results;
}

std::vector<std::uint8_t> encode(const std::vector<std::uint8_t>& payload) {
  std::vector<std::uint8_t> frame(VB_MAX_FRAME);
  frame.resize(vb_encode_frame(payload.data(), static_cast<std::uint8_t>(payload.size()), frame.data()));
  return frame;
}

TEST(ValveBoardProtocol, CrcIsCcittFalse) {
  const char* check = "123456789";
  EXPECT_EQ(vb_crc16(reinterpret_cast<const std::uint8_t*>(check), 9), 0x29B1);
}

TEST(ValveBoardProtocol, FramesRoundTripThroughCobsWithZerosInside) {
  const std::vector<std::uint8_t> payload = {'P', 0, 0, 7, 0, 0, 0, 255, 0, 1, 0, 0, 0};
  const std::vector<std::uint8_t> frame = encode(payload);
  EXPECT_EQ(frame.size(), payload.size() + 4u);  // CRC, one COBS byte, delimiter
  for (std::size_t k = 0; k + 1 < frame.size(); ++k) EXPECT_NE(frame[k], 0) << "byte " << k;
  EXPECT_EQ(frame.back(), 0);
  vb_rx rx;
  vb_rx_init(&rx);
  EXPECT_EQ(pushAll(rx, frame), std::vector<int>{1});
  EXPECT_EQ(std::vector<std::uint8_t>(rx.payload, rx.payload + rx.size), payload);
}

TEST(ValveBoardProtocol, ACutFrameFailsItsCrcAndTheNextFrameIsRead) {
  ValveDrive drive{{0.25, -0.5, 1.0}, -1.0};
  std::uint8_t frame[VB_MAX_FRAME];
  const std::size_t n = encodeValveFrame(drive, 9, frame);
  std::vector<std::uint8_t> stream(frame, frame + n / 2);  // cut: the write missed its deadline
  stream.push_back(0);                                     // the host's resynchronising delimiter
  stream.insert(stream.end(), frame, frame + n);
  vb_rx rx;
  vb_rx_init(&rx);
  EXPECT_EQ(pushAll(rx, stream), (std::vector<int>{-1, 1}));
  EXPECT_EQ(rx.payload[0], VB_TYPE_VALVES);
  EXPECT_EQ(rx.payload[1], 9);
  EXPECT_EQ(vb_get_i16(rx.payload + 2), 2500);
  EXPECT_EQ(vb_get_i16(rx.payload + 4), -5000);
  EXPECT_EQ(vb_get_i16(rx.payload + 8), -10000);
  // Every single flipped bit of a frame is caught.
  for (std::size_t bit = 0; bit < 8 * (n - 1); ++bit) {
    std::vector<std::uint8_t> bad(frame, frame + n);
    bad[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    bad.push_back(0);
    vb_rx_init(&rx);
    for (int r : pushAll(rx, bad)) EXPECT_NE(r, 1) << "bit " << bit;
  }
}

TEST(ValveBoardProtocol, PressureFramesOutsideTheGaugeRangeAreRejected) {
  std::vector<std::uint8_t> p(VB_PRESSURES_PAYLOAD, 0);
  p[0] = VB_TYPE_PRESSURES;
  vb_put_i16(p.data() + 5, 150);  // 1.5 kPa
  PressureReading r;
  std::uint8_t status = 0;
  EXPECT_TRUE(decodePressureFrame(p.data(), p.size(), r, status));
  EXPECT_DOUBLE_EQ(r.spam_kpa[0], 1.5);
  vb_put_i16(p.data() + 7, 25000);  // 250 kPa: not an MPX5100 reading
  EXPECT_FALSE(decodePressureFrame(p.data(), p.size(), r, status));
  EXPECT_FALSE(decodePressureFrame(p.data(), p.size() - 1, r, status));
}

TEST(ValveLinkBudget, FitsAt115200AndNamesTheNumbersWhenItDoesNot) {
  const SerialLinkBudget b = valveLinkBudget(115200, 500.0);
  EXPECT_EQ(b.host_frame_bytes, 14);
  EXPECT_EQ(b.board_frame_bytes, 17);
  EXPECT_DOUBLE_EQ(b.hostBitsPerSecond(), 70000.0);
  EXPECT_DOUBLE_EQ(b.boardBitsPerSecond(), 85000.0);
  EXPECT_TRUE(b.fits());
  EXPECT_NEAR(b.worstUtilization(), 0.738, 1e-3);
  // The first protocol's 37-byte text line at 500 Hz did not: 185000 bit/s on 115200.
  EXPECT_GT(37 * kUartBitsPerByte * 500.0 / 115200, 1.0);
  try {
    requireValveLinkFits(57600, 500.0);
    FAIL() << "57600 baud accepted";
  } catch (const InvalidInput& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("serial.baud"), std::string::npos) << what;
    EXPECT_NE(what.find("board->host 17 B x 500 Hz = 85000 bit/s (147.6 % of 57600 baud)"), std::string::npos) << what;
    EXPECT_NE(what.find("80 %"), std::string::npos) << what;
  }
  EXPECT_NO_THROW(requireValveLinkFits(57600, 250.0));
}

TEST(ValveLinkBudget, TheValvesConfigRefusesALinkThatDoesNotFit) {
  const std::string dir = testing::makeTemporaryDirectory("budget");
  testing::writeFile(dir + "/valves.yaml", "robot: " + std::string(VINE_SOURCE_DIR) +
                                               "/config/robot.yaml\nbackend: serial\nserial: {device: /dev/null, baud: 57600}\n"
                                               "loop_rate_hz: 500\n");
  const testing::CommandResult r =
      testing::runCommand("timeout 10 " + vineValves() + " --lcm-url memq:// --config " + dir + "/valves.yaml");
  EXPECT_EQ(r.exit_status, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("valves.yaml:3: serial.baud: the valve link does not fit: host->board 14 B x 500 Hz"), std::string::npos)
      << r.err;
}

// The firmware logic with a recording hardware interface.
struct RecordingHal {
  std::uint16_t counts[VB_CHANNELS];
  std::uint16_t fill[VB_CHANNELS] = {}, vent[VB_CHANNELS] = {};
  std::vector<std::uint8_t> sent;
  vb_board board{};

  RecordingHal() {
    for (auto& c : counts) c = static_cast<std::uint16_t>(0.04 * VB_ADC_FULL_SCALE);  // ambient
    const vb_hal hal{this,
                     [](void* s, std::uint8_t ch) { return static_cast<RecordingHal*>(s)->counts[ch]; },
                     [](void* s, std::uint8_t ch, std::uint16_t f, std::uint16_t v) {
                       static_cast<RecordingHal*>(s)->fill[ch] = f;
                       static_cast<RecordingHal*>(s)->vent[ch] = v;
                     },
                     [](void* s, const std::uint8_t* d, std::uint8_t n) {
                       auto& out = static_cast<RecordingHal*>(s)->sent;
                       out.insert(out.end(), d, d + n);
                     }};
    vb_init(&board, &hal);
  }
  void receive(const std::uint8_t* bytes, std::size_t n, std::uint16_t now_ms) {
    for (std::size_t k = 0; k < n; ++k) vb_receive(&board, bytes[k], now_ms);
  }
  void sendValves(const ValveDrive& d, std::uint8_t seq, std::uint16_t now_ms) {
    std::uint8_t frame[VB_MAX_FRAME];
    receive(frame, encodeValveFrame(d, seq, frame), now_ms);
  }
  bool spamVentsOpenFillsClosed() const {
    for (int ch = 0; ch < VB_CHANNELS; ++ch) {
      if (fill[ch] != 0) return false;
      if (ch < 3 && vent[ch] != VB_DRIVE_FULL_SCALE) return false;
    }
    return vent[3] == 0;  // the main tube holds
  }
};

TEST(ValveBoardFirmware, VentsAtPowerUpDrivesOnFramesAndItsWatchdogVentsAfter100ms) {
  RecordingHal hal;
  EXPECT_TRUE(hal.spamVentsOpenFillsClosed());
  hal.sendValves(ValveDrive{{0.5, -0.25, 0.0}, 0.75}, 1, 1000);
  EXPECT_EQ(hal.fill[0], 5000);
  EXPECT_EQ(hal.vent[1], 2500);
  EXPECT_EQ(hal.fill[3], 7500);
  // Answered with one pressure frame echoing the sequence.
  vb_rx rx;
  vb_rx_init(&rx);
  EXPECT_EQ(pushAll(rx, hal.sent), std::vector<int>{1});
  PressureReading r;
  std::uint8_t status = 0xFF;
  ASSERT_TRUE(decodePressureFrame(rx.payload, rx.size, r, status));
  EXPECT_EQ(rx.payload[1], 1);
  EXPECT_EQ(status & VB_STATUS_WATCHDOG_VENTED, 0);
  EXPECT_NEAR(r.spam_kpa[0], 0.0, 0.02);
  vb_tick(&hal.board, 1100);  // 100 ms: still within
  EXPECT_EQ(hal.fill[0], 5000);
  vb_tick(&hal.board, 1101);
  EXPECT_TRUE(hal.spamVentsOpenFillsClosed());
  // A garbled frame does not feed the watchdog; a good one does.
  hal.sendValves(ValveDrive{{0.5, 0, 0}, 0}, 2, 1200);
  const std::uint8_t junk[] = {1, 2, 3, 4, 5, 0};
  for (int t = 1210; t < 1400; t += 10) {
    hal.receive(junk, sizeof junk, static_cast<std::uint16_t>(t));
    vb_tick(&hal.board, static_cast<std::uint16_t>(t));
  }
  EXPECT_TRUE(hal.spamVentsOpenFillsClosed());
  EXPECT_GE(hal.board.bad_frames, 19u);
}

TEST(ValveBoardFirmware, WatchdogWorksAcrossTheMillisecondClockWrap) {
  RecordingHal hal;
  hal.sendValves(ValveDrive{{0.5, 0, 0}, 0}, 1, 65500);
  vb_tick(&hal.board, 64);  // 100 ms later, past the 16-bit wrap
  EXPECT_EQ(hal.fill[0], 5000);
  vb_tick(&hal.board, 70);
  EXPECT_TRUE(hal.spamVentsOpenFillsClosed());
}

TEST(ValveBoardFirmware, ZeroesAtAmbientAndRefusesAPressurisedChamber) {
  RecordingHal hal;
  const std::uint8_t zero[VB_ZERO_PAYLOAD] = {VB_TYPE_ZERO, 4};
  std::uint8_t frame[VB_MAX_FRAME];
  hal.counts[2] = static_cast<std::uint16_t>((0.04 + 0.009 * 0.3) * VB_ADC_FULL_SCALE);  // 0.3 kPa offset
  hal.receive(frame, vb_encode_frame(zero, sizeof zero, frame), 0);
  ASSERT_EQ(hal.board.zero_frames, 1u);
  hal.sent.clear();
  hal.sendValves(ValveDrive{}, 5, 10);
  vb_rx rx;
  vb_rx_init(&rx);
  pushAll(rx, hal.sent);
  PressureReading r;
  std::uint8_t status = 0;
  ASSERT_TRUE(decodePressureFrame(rx.payload, rx.size, r, status));
  EXPECT_NEAR(r.spam_kpa[2], 0.0, 0.02);
  EXPECT_TRUE(status & VB_STATUS_ZEROED);
  hal.counts[1] = static_cast<std::uint16_t>((0.04 + 0.009 * 8.0) * VB_ADC_FULL_SCALE);  // 8 kPa: not ambient
  hal.sent.clear();
  hal.receive(frame, vb_encode_frame(zero, sizeof zero, frame), 20);
  EXPECT_EQ(hal.board.zero_refused, 1u);
  EXPECT_TRUE(hal.sent.empty());  // no acknowledgement
}

// The controller at 500 Hz in real time against the firmware on a pty that carries only
// what a UART at `line_baud` carries.
struct LinkRun {
  std::int64_t host_frames = 0, board_frames = 0, readings = 0, missed = 0;
  bool stalled = false;
  double max_reading_age_ms = 0.0;
  // Frames between the last one sent and the one the newest reading answered, each step
  // after the first half second: a link that keeps up stays near 1; one that does not piles
  // frames up in its buffers and the lag grows.
  std::vector<int> lag_frames;
  double medianLag() const {
    std::vector<int> v = lag_frames;
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  }
};

LinkRun runLinkAt(int line_baud, int configured_baud, double seconds) {
  testing::FakeValveBoard board;
  board.line_baud = line_baud;
  SerialValveBackend backend(board.devicePath(), configured_baud, 500.0);
  bus::InMemoryBus bus;
  ValveControllerOptions options;
  options.limits = RobotLimits{};
  ValveController controller(options, bus, backend);
  board.startRealTime();
  LinkRun run;
  const auto start = Clock::now();
  auto due = start;
  std::int64_t sequence = 0;
  while (Clock::now() - start < std::chrono::duration<double>(seconds)) {
    const std::int64_t now = std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - start).count();
    vine_lcm::pressure_command_t c{};
    c.utime = now;
    c.sequence = ++sequence;
    c.spam_pressure_kpa[0] = 3.0;
    bus::publish(bus, bus::channels::kPressureCommand, c);
    bus.dispatch(0);
    controller.step(now);
    if (now > 500000 && backend.latestReading()) {  // after the first half second
      run.max_reading_age_ms = std::max(run.max_reading_age_ms, (now - backend.latestReading()->utime) * 1e-3);
      run.lag_frames.push_back(static_cast<std::uint8_t>(backend.lastSentSequence() - backend.lastEchoedSequence()));
    }
    run.stalled |= backend.linkStalled();
    due += std::chrono::microseconds(2000);
    std::this_thread::sleep_until(due);
  }
  board.stopRealTime();
  run.host_frames = backend.counters().frames_sent;
  run.missed = backend.counters().frames_missed;
  run.board_frames = board.valveFrames();
  run.readings = backend.readingsReceived();
  return run;
}

TEST(SerialValveLink, CarriesEveryFrameAt500HzOnA115200BaudLine) {
  const LinkRun run = runLinkAt(115200, 115200, 3.0);
  std::cout << "115200 baud line: host sent " << run.host_frames << " frames (" << run.missed << " missed), board took "
            << run.board_frames << ", host read " << run.readings << " pressure frames; median lag "
            << run.medianLag() << " frames; oldest reading " << run.max_reading_age_ms
            << " ms (scheduling of this loaded machine included)" << std::endl;
  EXPECT_EQ(run.missed, 0);
  EXPECT_FALSE(run.stalled);
  EXPECT_GE(run.board_frames, run.host_frames - 5);  // the last few are in flight at the end
  EXPECT_GE(run.readings, run.host_frames - 10);
  EXPECT_LE(run.medianLag(), 2.0);  // each reading answers the frame sent one period before
}

TEST(SerialValveLink, ALineSlowerThanConfiguredFallsBehind) {
  // The same run on a line that carries half of what the host was told: the test can fail.
  const LinkRun run = runLinkAt(57600, 115200, 2.0);
  std::cout << "57600 baud line, host told 115200: host sent " << run.host_frames << ", board took " << run.board_frames
            << ", median lag " << run.medianLag() << " frames" << std::endl;
  // 57600 baud carries 5760 B/s: 411 of the 500 valve frames (14 B) a second, and 339 of
  // the pressure frames (17 B).
  EXPECT_LT(run.board_frames, 0.9 * run.host_frames);
  EXPECT_LT(run.readings, 0.75 * run.host_frames);
  EXPECT_GT(run.medianLag(), 10.0);
}

// --- vine-valves on a link whose reader stops -----------------------------------------

struct Process {
  pid_t pid = -1;
  std::string out_path, err_path;
  ~Process() {
    if (pid > 0) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
  }
};

Process spawn(const std::vector<std::string>& args, const std::string& dir, const std::vector<std::string>& extra_env = {}) {
  Process p;
  p.out_path = dir + "/stdout";
  p.err_path = dir + "/stderr";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, p.out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, p.err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::vector<std::string> env_strings(extra_env);
  for (char** e = environ; *e; ++e) env_strings.emplace_back(*e);
  std::vector<char*> envp;
  for (std::string& e : env_strings) envp.push_back(e.data());
  envp.push_back(nullptr);
  if (posix_spawn(&p.pid, argv[0], &actions, nullptr, argv.data(), envp.data()) != 0) p.pid = -1;
  posix_spawn_file_actions_destroy(&actions);
  return p;
}

// CPU seconds (user + system) of a process, from /proc/PID/stat.
double cpuSeconds(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::istringstream fields(stat.substr(stat.rfind(')') + 2));
  std::string f;
  double ticks = 0.0;
  for (int k = 3; k <= 15 && fields >> f; ++k) {
    if (k == 14 || k == 15) ticks += std::stod(f);  // utime, stime
  }
  return ticks / static_cast<double>(sysconf(_SC_CLK_TCK));
}

bool waitFor(const std::function<bool()>& done, double seconds) {
  const auto end = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return done();
}

// A folder with valves.yaml for `device` at 115200 baud (normal scheduling: a spinning
// SCHED_FIFO process would take a core from the machine).
std::string valvesConfigFor(const std::string& device, const std::string& name) {
  const std::string dir = testing::makeTemporaryDirectory(name);
  testing::writeFile(dir + "/valves.yaml", "robot: " + std::string(VINE_SOURCE_DIR) + "/config/robot.yaml\nbackend: serial\n"
                                               "serial: {device: " + device + ", baud: 115200}\nrealtime_priority: 0\n");
  return dir;
}

TEST(SerialValveLink, AStalledReaderNeitherHangsNorSpinsVineValvesAndSigtermEndsItWithin100ms) {
  testing::FakeValveBoard board;
  const std::string dir = valvesConfigFor(board.devicePath(), "stall");
  board.startRealTime();
  Process valves = spawn({vineValves(), "--lcm-url", "memq://", "--config",
                          dir + "/valves.yaml"}, dir);
  ASSERT_GT(valves.pid, 0);
  // Healthy first: the host writes and the board answers every frame.
  ASSERT_TRUE(waitFor([&] { return board.bytesReceived() > 4000; }, 10.0)) << testing::readFile(valves.err_path);
  EXPECT_GT(board.valveFrames(), 200);
  // The reader stops, long ago: the host-to-board buffer is full.
  board.stop_reading = true;
  const std::size_t filled = board.pty().fillHostToDeviceBuffer();
  std::cout << "pty buffer filled with " << filled << " bytes" << std::endl;
  const bool reported = waitFor([&] { return testing::readFile(valves.err_path).find("valve link stalled") != std::string::npos; }, 1.0);
  EXPECT_TRUE(reported) << testing::readFile(valves.err_path);
  // The board's own watchdog has vented its side too.
  EXPECT_TRUE(waitFor([&] { return board.firmware().vented != 0; }, 0.5));
  EXPECT_EQ(board.last_drive.spam[0], -1.0);
  // Not spinning: CPU use over one second of the stall.
  const double cpu0 = cpuSeconds(valves.pid);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const double cpu_fraction = cpuSeconds(valves.pid) - cpu0;
  std::cout << "vine-valves CPU during the stall: " << 100.0 * cpu_fraction << " %" << std::endl;
  EXPECT_LT(cpu_fraction, 0.3);
  // SIGTERM while stalled: out within 100 ms, exit 0.
  const auto sent = Clock::now();
  kill(valves.pid, SIGTERM);
  int status = 0;
  const bool exited = waitFor([&] { return waitpid(valves.pid, &status, WNOHANG) == valves.pid; }, 3.0);
  const double exit_ms = std::chrono::duration<double, std::milli>(Clock::now() - sent).count();
  std::cout << "vine-valves exit " << exit_ms << " ms after SIGTERM" << std::endl;
  ASSERT_TRUE(exited) << "vine-valves still running 3 s after SIGTERM";
  valves.pid = -1;
  EXPECT_LT(exit_ms, 100.0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << testing::readFile(valves.err_path);
  board.stopRealTime();
}

TEST(SerialValveLink, SigtermEndsVineValvesWithin100msWhileTheBoardIsSilent) {
  // No board answering at all (a board that never booted): vented, stale, and still prompt.
  testing::PseudoTerminal pty;
  const std::string dir = valvesConfigFor(pty.devicePath(), "silent");
  // As under a systemd unit with Type=notify and WatchdogSec=: a socket for its notifications.
  const std::string notify_path = dir + "/notify";
  const int notify_fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, notify_path.c_str(), sizeof addr.sun_path - 1);
  ASSERT_EQ(bind(notify_fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0);
  Process valves = spawn({vineValves(), "--lcm-url", "memq://", "--config",
                          dir + "/valves.yaml"}, dir, {"NOTIFY_SOCKET=" + notify_path});
  ASSERT_GT(valves.pid, 0);
  ASSERT_TRUE(waitFor([&] { return testing::readFile(valves.out_path).find("effective config") != std::string::npos; }, 10.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // long enough to fill the pty at 500 Hz
  const auto sent = Clock::now();
  kill(valves.pid, SIGTERM);
  int status = 0;
  ASSERT_TRUE(waitFor([&] { return waitpid(valves.pid, &status, WNOHANG) == valves.pid; }, 3.0));
  valves.pid = -1;
  const double exit_ms = std::chrono::duration<double, std::milli>(Clock::now() - sent).count();
  std::cout << "vine-valves exit " << exit_ms << " ms after SIGTERM (silent board)" << std::endl;
  EXPECT_LT(exit_ms, 100.0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  // Its last frame vents.
  vb_rx rx;
  vb_rx_init(&rx);
  std::uint8_t last_spam_drive_seen = 0;
  for (std::uint8_t b : pty.readAvailable()) {
    if (vb_rx_push(&rx, b) == 1 && rx.payload[0] == VB_TYPE_VALVES) {
      last_spam_drive_seen = vb_get_i16(rx.payload + 2) == -VB_DRIVE_FULL_SCALE;
    }
  }
  EXPECT_TRUE(last_spam_drive_seen);
  // systemd was told it is ready, and its watchdog was fed while the loop ran (~10 Hz).
  std::vector<std::string> notes;
  char note[256];
  ssize_t n;
  while ((n = recv(notify_fd, note, sizeof note, 0)) > 0) notes.emplace_back(note, static_cast<std::size_t>(n));
  close(notify_fd);
  ASSERT_FALSE(notes.empty());
  EXPECT_EQ(notes.front(), "READY=1");
  EXPECT_GE(std::count(notes.begin(), notes.end(), "WATCHDOG=1"), 10);
}

TEST(SerialValveLink, ABoardThatDisappearsEndsVineValvesAtOnceWithAnErrorForItsSupervisor) {
  testing::FakeValveBoard board;
  const std::string dir = valvesConfigFor(board.devicePath(), "unplugged");
  board.startRealTime();
  Process valves = spawn({vineValves(), "--lcm-url", "memq://", "--config", dir + "/valves.yaml"}, dir);
  ASSERT_GT(valves.pid, 0);
  ASSERT_TRUE(waitFor([&] { return board.valveFrames() > 100; }, 10.0)) << testing::readFile(valves.err_path);
  board.stopRealTime();
  const auto unplugged = Clock::now();
  board.pty().hangUp();
  int status = 0;
  ASSERT_TRUE(waitFor([&] { return waitpid(valves.pid, &status, WNOHANG) == valves.pid; }, 3.0));
  valves.pid = -1;
  const double exit_ms = std::chrono::duration<double, std::milli>(Clock::now() - unplugged).count();
  std::cout << "vine-valves exit " << exit_ms << " ms after the board disappeared" << std::endl;
  EXPECT_LT(exit_ms, 100.0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1);  // a failure: restart it (launcher, systemd)
  EXPECT_NE(testing::readFile(valves.err_path).find(board.devicePath()), std::string::npos) << testing::readFile(valves.err_path);
}

TEST(SerialPort, ANonSerialPathIsAClearError) {
  try {
    SerialPort port("/dev/null", 115200);
    FAIL();
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/null: not a serial port (tcgetattr:"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vine::nodes
