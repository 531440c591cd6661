#pragma once
// Progress of a long call (loading a mesh, a bake, writing a file, Exaggerated Shading's
// precompute): called on the calling thread with the stage's name ("reading", "welding",
// "writing", "shading level 2 of 3", ...) and the share of the whole call done before this
// report, in [0, 1]; a call that reports ends with ("done", 1). Reports come at most every 1%
// or so, never per element. An empty function is not called. An exception it throws ends the
// call and propagates (what the call had written is removed, as for any other failure).
#include <functional>
#include <string>

namespace aer {

using ProgressCallback = std::function<void(const std::string& stage, float done)>;

}  // namespace aer
