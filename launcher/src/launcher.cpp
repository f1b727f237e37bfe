#include "vine/launcher/launcher.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <thread>

#include "vine/app/process_bus.hpp"
#include "vine/app/process_loop.hpp"
#include "vine/bus/lcm_log.hpp"
#include "vine/demand.hpp"
#include "vine/io/yaml_archive.hpp"

namespace vine::launcher {
namespace {

using Clock = std::chrono::steady_clock;

std::string utcStamp() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%dT%H%M%SZ", std::gmtime(&t));
  return buf;
}

std::string resolveExecutable(const std::string& name, const std::string& executable_dir,
                              const std::string& venv_bin_dir) {
  if (name.find('/') != std::string::npos) return name;
  for (const std::string& dir : {executable_dir, venv_bin_dir}) {
    const std::filesystem::path candidate = std::filesystem::path(dir) / name;
    if (!dir.empty() && access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return name;  // execvp searches PATH
}

bool onPath(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "";
  for (std::size_t start = 0; start <= dirs.size();) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const std::string dir = dirs.substr(start, end - start);
    if (!dir.empty() && access((std::filesystem::path(dir) / name).c_str(), X_OK) == 0) return true;
    start = end + 1;
  }
  return false;
}

// Every program of the launch is found before any starts: a child whose exec fails dies
// silently in the fork (a missing lcm-logger surfaced only later as "cannot read the LCM
// log"), so a missing program is named here and nothing is started or created.
void requireExecutables(const LaunchConfig& config, const std::string& executable_dir,
                        const std::string& venv_bin_dir) {
  std::vector<std::string> names;
  if (config.log_enabled) names.push_back("lcm-logger");
  for (const ProcessSpec& spec : config.processes) {
    if (spec.enabled && !spec.command.empty()) names.push_back(spec.command[0]);
  }
  for (const std::string& name : names) {
    const std::string resolved = resolveExecutable(name, executable_dir, venv_bin_dir);
    const bool found = resolved.find('/') != std::string::npos ? access(resolved.c_str(), X_OK) == 0 : onPath(name);
    if (found) continue;
    throw InvalidInput("launch: '" + name + "' is not an executable in " +
                       (executable_dir.empty() ? std::string() : executable_dir + ", ") +
                       (venv_bin_dir.empty() ? std::string() : venv_bin_dir + ", ") +
                       "or on PATH" +
                       (name == "lcm-logger" ? " (LCM's logger: scripts/setup.sh installs it into .venv)" : ""));
  }
}

// `output_path` non-empty: the child's stdout and stderr are appended to that file.
pid_t spawn(const std::vector<std::string>& argv, const LaunchConfig& config, const std::string& output_path = "") {
  const pid_t launcher_pid = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    setpgid(0, 0);  // own process group: a terminal's Ctrl-C reaches the launcher only
    // A launcher that dies without stopping its processes (SIGKILL, SIGPIPE on a closed pipe)
    // takes them with it: SIGTERM, which every Vine process handles as a clean stop (the valve
    // controller then vents). Left running, they would keep commanding the robot unwatched.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != launcher_pid) _exit(1);  // it died before prctl took effect
    setenv("LCM_DEFAULT_URL", config.lcm_url.c_str(), 1);
    if (!config.key_file.empty()) setenv(app::kKeyFileEnvironment, config.key_file.c_str(), 1);
    if (!output_path.empty()) {
      const int fd = open(output_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (fd >= 0) {
        dup2(fd, STDOUT_FILENO);
        dup2(fd, STDERR_FILENO);
        close(fd);
      }
    }
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execvp(args[0], args.data());
    std::perror(("vine-launch: cannot start " + argv[0]).c_str());
    _exit(127);
  }
  return pid;
}

std::string outputPath(const LaunchConfig& config, const std::string& name) {
  return config.output_directory.empty() ? "" : config.output_directory + "/" + name + ".log";
}

int exitStatusOf(int status) {
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

bool shouldRestart(const ProcessRecord& p) {
  if (p.restarts >= p.spec.max_restarts) return false;
  if (p.spec.restart == RestartPolicy::kAlways) return true;
  return p.spec.restart == RestartPolicy::kOnFailure && p.last_exit_status != 0;
}

void stopProcess(ProcessRecord& p, int signal_number, double timeout_s) {
  if (!p.running) return;
  kill(p.pid, signal_number);
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (Clock::now() < deadline) {
    if (waitpid(p.pid, &status, WNOHANG) == p.pid) {
      p.running = false;
      p.last_exit_status = exitStatusOf(status);
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::cerr << "vine-launch: " << p.spec.name << " did not stop in " << timeout_s << " s: SIGKILL" << std::endl;
  kill(p.pid, SIGKILL);
  waitpid(p.pid, &status, 0);
  p.running = false;
  p.last_exit_status = exitStatusOf(status);
}

// The log ends on a whole event: lcm-logger closes it cleanly on SIGINT, but one stopped by
// SIGKILL (or by a full disk) leaves its last event cut; that tail is cut off here, so every
// reader (LCM's, vine replay, vine plot) gets whole events only. Corruption inside the log is
// left as it is (the readers refuse it).
void endLogOnWholeEvent(const std::string& path, std::ostream& report) {
  std::uint64_t cut_at = 0;
  std::string what;
  {
    bus::LcmLogReader reader(path);
    bus::LogEvent event;
    while (reader.next(event, [](const std::string&) { return false; })) {
    }
    if (!reader.defect() || !reader.defect()->truncated_tail) return;
    cut_at = reader.defect()->offset;
    what = reader.defect()->what;
  }
  std::filesystem::resize_file(path, cut_at);
  report << "vine-launch: " << path << ": removed a cut last event at byte " << cut_at << " (" << what << ")" << std::endl;
}

// The bus key: made (0600) if missing, else checked (owner only, 64 hex digits) before any
// process starts, so a bad key stops the launch with one clear error.
void prepareKey(const std::string& key_file) {
  if (key_file.empty()) return;
  if (!std::filesystem::exists(key_file)) {
    if (std::filesystem::path(key_file).has_parent_path()) {
      std::filesystem::create_directories(std::filesystem::path(key_file).parent_path());
    }
    bus::BusKey::generate(key_file);
    std::cout << "vine-launch: made a new bus key " << key_file << " (give it to `vine op --key-file`)" << std::endl;
  } else {
    bus::BusKey::load(key_file);
  }
}

constexpr io::EnumName<RestartPolicy> kRestartNames[] = {
    {RestartPolicy::kNever, "never"}, {RestartPolicy::kOnFailure, "on-failure"}, {RestartPolicy::kAlways, "always"}};

void validate(const LaunchConfig& config) {
  if (config.processes.empty()) throw ConfigError("processes", "must be a non-empty list");
  for (std::size_t k = 0; k < config.processes.size(); ++k) {
    if (config.processes[k].command.empty()) {
      throw ConfigError("processes[" + std::to_string(k) + "].command", "must be a non-empty list");
    }
  }
  if (!(config.stop_timeout_s > 0)) throw ConfigError("stop_timeout_s", "must be > 0");
  if (!(config.duration_s >= 0)) throw ConfigError("duration_s", "must be >= 0");
}

}  // namespace

// The launch file's description (config/launch/*.yaml): every key optional
// but processes and each process's name and command.
template <typename Archive>
void describe(Archive& a, ProcessSpec& p) {
  a.required("name", p.name);
  a.required("command", p.command);
  a.optional("restart", io::named(p.restart, kRestartNames));
  a.optional("max_restarts", p.max_restarts);
  a.optional("restart_delay_s", p.restart_delay_s);
  a.optional("enabled", p.enabled);
}

template <typename Archive>
void describe(Archive& a, LaunchConfig& c) {
  a.field("lcm_url", c.lcm_url);
  a.field("stop_timeout_s", c.stop_timeout_s);
  a.field("duration_s", c.duration_s);
  a.field("key_file", c.key_file);
  a.field("log", io::group([&](auto& log) {
            log.field("enabled", c.log_enabled);
            log.field("directory", c.log_directory);
            log.field("channels", c.log_channels);
          }));
  a.required("processes", c.processes);
}

LaunchConfig loadLaunchConfig(const std::string& path) {
  io::YamlDocument document = io::YamlDocument::load(path);
  const auto config = io::readYaml<LaunchConfig>(document, io::Presence::kOptional);
  document.validateWithLines([&] { validate(config); });
  return config;
}

ToolDirectories toolDirectoriesOfThisExecutable() {
  const std::filesystem::path self = std::filesystem::canonical("/proc/self/exe").parent_path();
  return {self.string(), (self.parent_path().parent_path() / ".venv" / "bin").string()};
}

void setProcessOption(LaunchConfig& config, const std::string& process, const std::string& option,
                      const std::string& value) {
  for (ProcessSpec& p : config.processes) {
    if (p.name != process) continue;
    auto it = std::find(p.command.begin(), p.command.end(), option);
    if (it != p.command.end() && it + 1 != p.command.end()) {
      *(it + 1) = value;
    } else {
      p.command.insert(p.command.end(), {option, value});
    }
    return;
  }
  throw InvalidInput("launch file: no process named '" + process + "' (for " + option + " " + value + ")");
}

const ProcessRecord* findProcess(const LaunchResult& result, const std::string& name) {
  for (const ProcessRecord& p : result.processes) {
    if (p.spec.name == name) return &p;
  }
  return nullptr;
}

LaunchResult runLaunch(const LaunchConfig& config, const std::string& executable_dir,
                       const std::string& venv_bin_dir, const std::function<bool()>& poll) {
  requireExecutables(config, executable_dir, venv_bin_dir);
  LaunchResult result;
  result.run_directory = (std::filesystem::path(config.log_directory) /
                          (config.run_name.empty() ? utcStamp() : config.run_name)).string();
  std::filesystem::create_directories(result.run_directory);
  prepareKey(config.key_file);
  ProcessRecord logger;
  if (config.log_enabled) {
    result.log_path = result.run_directory + "/vine.lcmlog";
    logger.spec = {"lcm-logger", {resolveExecutable("lcm-logger", executable_dir, venv_bin_dir), "--quiet",
                                  "--lcm-url=" + config.lcm_url, "--channel=" + config.log_channels, "--force",
                                  result.log_path}};
    logger.pid = spawn(logger.spec.command, config);
    logger.running = true;
  }
  for (const ProcessSpec& spec : config.processes) {
    if (!spec.enabled) continue;
    ProcessRecord p;
    p.spec = spec;
    p.spec.command[0] = resolveExecutable(spec.command[0], executable_dir, venv_bin_dir);
    p.pid = spawn(p.spec.command, config, outputPath(config, spec.name));
    p.running = true;
    *config.report << "vine-launch: started " << spec.name << " (pid " << p.pid << ")" << std::endl;
    result.processes.push_back(p);
  }
  const auto start = Clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  while (!app::stopRequested() && (config.duration_s <= 0 || elapsed() < config.duration_s)) {
    bool any_alive = false;
    for (ProcessRecord& p : result.processes) {
      int status = 0;
      if (p.running && waitpid(p.pid, &status, WNOHANG) == p.pid) {
        p.running = false;
        p.last_exit_status = exitStatusOf(status);
        *config.report << "vine-launch: " << p.spec.name << " exited with " << p.last_exit_status << std::endl;
        if (shouldRestart(p)) p.restart_at_s = elapsed() + p.spec.restart_delay_s;
      }
      if (!p.running && p.restart_at_s >= 0 && elapsed() >= p.restart_at_s) {
        p.pid = spawn(p.spec.command, config, outputPath(config, p.spec.name));
        p.running = true;
        p.restart_at_s = -1.0;
        ++p.restarts;
        *config.report << "vine-launch: restarted " << p.spec.name << " (pid " << p.pid << ", restart " << p.restarts << ")" << std::endl;
      }
      any_alive |= p.running || p.restart_at_s >= 0;
    }
    if (!any_alive) break;
    if (!poll) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    } else if (!poll()) {
      break;
    }
  }
  for (ProcessRecord& p : result.processes) stopProcess(p, SIGTERM, config.stop_timeout_s);
  if (logger.running) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // last messages in flight
    stopProcess(logger, SIGINT, config.stop_timeout_s);
    if (logger.last_exit_status != 0) {
      *config.report << "vine-launch: lcm-logger exited with " << logger.last_exit_status << std::endl;
    }
  }
  if (!result.log_path.empty() && std::filesystem::exists(result.log_path)) {
    endLogOnWholeEvent(result.log_path, *config.report);
  }
  return result;
}

nlohmann::json processesJson(const LaunchResult& result) {
  nlohmann::json processes = nlohmann::json::object();
  for (const ProcessRecord& p : result.processes) {
    processes[p.spec.name] = {{"restarts", p.restarts}, {"last_exit_status", p.last_exit_status}};
  }
  return processes;
}

}  // namespace vine::launcher
