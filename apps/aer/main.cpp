// aer: adaptive enhancement rendering, command line.
#include "../common/app_main.hpp"
#include "../common/progress.hpp"
#include "aer/version.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"aer: adaptive enhancement rendering of triangle meshes (Wang et al. 2013)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", aer::versionText("aer"));
  // Anywhere on the line (the subcommands fall through to it): `aer bake x.ply -o x.aer
  // --progress`.
  app.add_flag("--progress", aer::app::progressForced(),
               "report long steps on stderr even when it is not a terminal");
  app.fallthrough();
  aer::cli::registerGen(app);
  aer::cli::registerInfo(app);
  aer::cli::registerBake(app);
  aer::cli::registerRender(app);
  aer::cli::registerMap(app);
  aer::cli::registerCompare(app);
  aer::cli::registerExport(app);
  aer::cli::registerDebugExport(app);
  aer::cli::registerEval(app);
  aer::cli::registerBench(app);
  // The subcommands' callbacks run inside parse; nothing is left to do after it.
  return aer::app::runMain(app, argc, argv, "aer", [] { return 0; });
}
