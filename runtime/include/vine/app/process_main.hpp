#pragma once
// The shared shape of every main: parse, load, print the effective config, build the node on
// an LcmBus, run at a rate until SIGINT/SIGTERM; bad input exits 2, failures 1.
#include <CLI/CLI.hpp>
#include <functional>
#include <iostream>
#include <string>

#include "vine/app/process_bus.hpp"
#include "vine/app/process_loop.hpp"
#include "vine/bus/message_bus.hpp"
#include "vine/demand.hpp"

namespace vine::app {

/// The exit statuses every main shares: parse `cli`, then run `body()`. --help exits 0; bad
/// arguments and vine::InvalidInput (bad input) print "NAME: error: ..." and exit 2; any other
/// exception prints "NAME: failed: ..." and exits 1.
/// --realtime-priority N (SCHED_FIFO for the process's loop, LoopOptions::realtime_priority),
/// the same option in every process.
inline void addRealtimePriorityOption(CLI::App& cli, int& priority) {
  cli.add_option("--realtime-priority", priority, "SCHED_FIFO priority 1..99 (0: normal scheduling)")
      ->capture_default_str()
      ->check(CLI::Range(0, 99));
}

inline int runMain(const std::string& name, CLI::App& cli, int argc, char** argv, const std::function<void()>& body) {
  try {
    cli.parse(argc, argv);
    body();
    return 0;
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return cli.exit(e);
    std::cerr << name << ": error: " << e.what() << std::endl;
    return 2;
  } catch (const InvalidInput& e) {
    std::cerr << name << ": error: " << e.what() << std::endl;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << name << ": failed: " << e.what() << std::endl;
    return 1;
  }
}

/// runMain for a node process: prints the resolved LCM URL and installs the stop signals
/// before `body()` builds and runs the node.
inline int runProcessMain(const std::string& name, CLI::App& cli, int argc, char** argv,
                          const std::string& lcm_url, const std::function<void()>& body) {
  return runMain(name, cli, argc, argv, [&] {
    std::cout << "# " << name << ": lcm_url " << bus::resolveLcmUrl(lcm_url) << std::endl;
    installStopSignals();
    body();
  });
}

}  // namespace vine::app
