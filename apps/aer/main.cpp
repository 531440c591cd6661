// aer: adaptive enhancement rendering, command line.
#include <cstdio>
#include <exception>
#include <new>

#include "aer/error.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"aer: adaptive enhancement rendering of triangle meshes (Wang et al. 2013)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "aer 0.1.0");
  aer::cli::registerGen(app);
  aer::cli::registerInfo(app);
  aer::cli::registerBake(app);
  aer::cli::registerRender(app);
  aer::cli::registerCompare(app);
  aer::cli::registerExport(app);
  aer::cli::registerDebugExport(app);
  aer::cli::registerEval(app);
  aer::cli::registerBench(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "aer: %s\n", e.what());
    return 1;
  } catch (const aer::Error& e) {
    std::fprintf(stderr, "aer: %s\n", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "aer: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "aer: %s\n", e.what());
    return 1;
  }
  return 0;
}
