#pragma once
// What both apps (aer, aer-view) do around their work: CLI11's help and version requests exit as
// CLI11 says; a bad command line prints "<name>: <what>"; every other failure prints
// "aer: <message>" (DESIGN "Conventions": aer::Error carries a message a user can act on) and
// exits with status 1. Header-only: the apps share no library of their own.
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <exception>
#include <new>

#include "aer/error.hpp"
#include "aer/io.hpp"
#include "large_pages.hpp"

namespace aer::app {

// Parses argv into app, then returns body()'s exit status; name prefixes command-line errors.
template <class Body>
int runMain(CLI::App& app, int argc, char** argv, const char* name, Body&& body) {
  preferHugePages(argv);
  // A file-size limit (ulimit -f) would kill the process in the middle of a write, leaving the
  // temporary file behind and no message; ignored, the write fails with EFBIG instead and
  // writeFileAtomic removes the temporary and reports "<path>: cannot write: File too large".
  std::signal(SIGXFSZ, SIG_IGN);
  // Ctrl+C or a kill in the middle of writing an output removes its temporary file (io.hpp).
  aer::installWriteCleanupHandlers();
  // A bake allocates and frees arrays of a few MB stage after stage; glibc maps each from the
  // kernel and unmaps it on free, so every stage pays its page faults again (a quarter of the
  // terrain's bake time was spent there). Served from the heap and kept, they are reused.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest
  mallopt(M_TRIM_THRESHOLD, 1024 << 20);
  try {
    app.parse(argc, argv);
    return body();
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: %s\n", name, e.what());
    return 1;
  } catch (const aer::Error& e) {
    std::fprintf(stderr, "aer: %s\n", e.what());
    return 1;
  } catch (const std::logic_error& e) {
    // A broken precondition inside aer (error.hpp): a bug to report, not the user's input.
    std::fprintf(stderr, "aer: internal error: %s\n", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "aer: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "aer: %s\n", e.what());
    return 1;
  }
}

}  // namespace aer::app
