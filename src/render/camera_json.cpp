// Camera files: {"eye": [x,y,z], "target": [x,y,z], "up": [x,y,z], "fov_deg": 40}.
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "aer/camera.hpp"
#include "aer/error.hpp"
#include "aer/io.hpp"

namespace aer {

namespace {

glm::vec3 readVec3(const nlohmann::json& j, const char* key, const std::string& name) {
  if (!j.contains(key)) throw Error(name + ": camera lacks \"" + key + "\"");
  const nlohmann::json& v = j.at(key);
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() ||
      !v[2].is_number()) {
    throw Error(name + ": camera \"" + key + "\" must be an array of three numbers");
  }
  const glm::vec3 out{v[0].get<float>(), v[1].get<float>(), v[2].get<float>()};
  if (!std::isfinite(out.x) || !std::isfinite(out.y) || !std::isfinite(out.z)) {
    throw Error(name + ": camera \"" + key + "\" is not finite");
  }
  return out;
}

}  // namespace

std::string cameraPoseToJson(const CameraPose& pose) {
  nlohmann::json j = {
      {"eye", {pose.eye.x, pose.eye.y, pose.eye.z}},
      {"target", {pose.target.x, pose.target.y, pose.target.z}},
      {"up", {pose.up.x, pose.up.y, pose.up.z}},
      {"fov_deg", pose.fov_deg},
  };
  if (pose.projection == Projection::kOrthographic) {
    j["projection"] = projectionName(pose.projection);
    j["ortho_height"] = pose.ortho_height;
    if (pose.ortho_width > 0.0f) j["ortho_width"] = pose.ortho_width;
  }
  return j.dump(2) + "\n";
}

CameraPose cameraPoseFromJson(const std::string& text, const std::string& name,
                              bool* says_projection) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw Error(name + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object()) throw Error(name + ": a camera file must hold a JSON object");
  CameraPose pose;
  pose.eye = readVec3(j, "eye", name);
  pose.target = readVec3(j, "target", name);
  pose.up = j.contains("up") ? readVec3(j, "up", name) : CameraPose{}.up;
  if (j.contains("fov_deg")) {
    if (!j["fov_deg"].is_number()) throw Error(name + ": camera \"fov_deg\" must be a number");
    pose.fov_deg = j["fov_deg"].get<float>();
  }
  if (!(pose.fov_deg > 0.0f && pose.fov_deg < 180.0f)) {
    throw Error(name + ": camera \"fov_deg\" must be between 0 and 180");
  }
  if (says_projection != nullptr) *says_projection = j.contains("projection");
  if (j.contains("projection")) {
    if (!j["projection"].is_string())
      throw Error(name + ": camera \"projection\" must be a string");
    try {
      pose.projection = parseProjection(j["projection"].get<std::string>());
    } catch (const Error& e) {
      throw Error(name + ": camera " + e.what());
    }
  }
  if (pose.projection == Projection::kOrthographic) {
    if (!j.contains("ortho_height") || !j["ortho_height"].is_number())
      throw Error(name + ": an orthographic camera needs \"ortho_height\", a number");
    pose.ortho_height = j["ortho_height"].get<float>();
    if (!(pose.ortho_height > 0.0f && std::isfinite(pose.ortho_height)))
      throw Error(name + ": camera \"ortho_height\" must be positive");
    if (j.contains("ortho_width")) {
      if (!j["ortho_width"].is_number())
        throw Error(name + ": camera \"ortho_width\" must be a number");
      pose.ortho_width = j["ortho_width"].get<float>();
      if (!(pose.ortho_width > 0.0f && std::isfinite(pose.ortho_width)))
        throw Error(name + ": camera \"ortho_width\" must be positive");
    }
  } else if (j.contains("ortho_height") || j.contains("ortho_width")) {
    throw Error(name +
                ": camera \"ortho_height\" or \"ortho_width\" given for a perspective camera");
  }
  return pose;
}

CameraPose loadCameraPose(const std::string& path, bool* says_projection) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open camera file");
  std::ostringstream text;
  text << in.rdbuf();
  return cameraPoseFromJson(text.str(), path, says_projection);
}

void saveCameraPose(const std::string& path, const CameraPose& pose) {
  const std::string text = cameraPoseToJson(pose);
  writeFileAtomic(path, text.data(), text.size());
}

}  // namespace aer
