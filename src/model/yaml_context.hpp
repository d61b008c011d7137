// Internal: what every YAML reader of the library shares (robot files, exercise files, design
// families): positions as file:line:col, errors naming the key, and readable node kinds.
#pragma once

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <string>

#include "cablekit/error.hpp"

namespace cablekit::detail {

/// File context for messages of the form file:line:col: key 'a.b': problem.
struct YamlContext {
  std::string file;

  /// file:line:col of a node (the file alone when the node has no position).
  std::string where(const YAML::Node& n) const {
    const YAML::Mark m = n.Mark();
    if (m.line < 0) return file;
    return fmt::format("{}:{}:{}", file, m.line + 1, m.column + 1);
  }
  /// Throws cablekit::Error "where: key 'path': msg".
  [[noreturn]] void fail(const YAML::Node& n, const std::string& path,
                         const std::string& msg) const {
    throw Error(fmt::format("{}: key '{}': {}", where(n), path, msg));
  }
};

/// What a node holds, for "expected ..., got ..." messages.
inline std::string describeNode(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Null:
      return "nothing (null)";
    case YAML::NodeType::Scalar:
      return "'" + n.Scalar() + "'";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    default:
      return "nothing";
  }
}

}  // namespace cablekit::detail
