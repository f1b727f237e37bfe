#pragma once
// The shared shape of every process main: parse, load, print the effective config, build the
// node on an LcmBus, run at a rate until SIGINT/SIGTERM; bad input exits 2, failures 1.
#include <CLI/CLI.hpp>
#include <functional>
#include <iostream>
#include <string>

#include "vine/app/process_bus.hpp"
#include "vine/app/process_loop.hpp"
#include "vine/bus/message_bus.hpp"
#include "vine/demand.hpp"

namespace vine::app {

/// `body(lcm_url)` builds and runs the node; exceptions become exit statuses.
inline int runProcessMain(const std::string& name, CLI::App& cli, int argc, char** argv,
                          const std::string& lcm_url, const std::function<void()>& body) {
  try {
    cli.parse(argc, argv);
    std::cout << "# " << name << ": lcm_url " << bus::resolveLcmUrl(lcm_url) << std::endl;
    installStopSignals();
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

}  // namespace vine::app
