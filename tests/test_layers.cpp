// The layers of ../shared/DESIGN.md: no header under include/cablekit/ and no source under src/
// includes a header of a layer above its own, and the umbrella header includes every header.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <set>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

/// The layers, bottom to top; a file may include its own layer and the layers before it. The
/// top-level headers (types.hpp, error.hpp) are below every layer; cablekit.hpp is exempt.
const std::vector<std::string> kLayers = {
    "model",  "kinematics", "trajectory", "statics", "indices", "workspace", "dynamics",
    "design", "control",    "session",    "device",  "log",     "console"};

constexpr int kBelowAll = -1;  // rank of the top-level headers
const fs::path kUmbrella = fs::path("include") / "cablekit" / "cablekit.hpp";

/// The project root: the parent of the tests folder.
fs::path projectRoot() {
  return fs::path(CABLEKIT_TEST_DATA_DIR).parent_path();
}

/// Where a file lies: its layer folder ("" for a top-level header) when it is under
/// include/cablekit/ or src/ of root, std::nullopt otherwise.
std::optional<std::string> folderOf(const fs::path& root, const fs::path& file) {
  const fs::path rel = file.lexically_normal().lexically_relative(root.lexically_normal());
  std::vector<std::string> parts;
  for (const auto& p : rel) parts.push_back(p.string());
  size_t skip = 0;
  if (parts.size() >= 2 && parts[0] == "include" && parts[1] == "cablekit")
    skip = 2;
  else if (!parts.empty() && parts[0] == "src")
    skip = 1;
  else
    return std::nullopt;
  if (parts.size() == skip + 1) return std::string();  // include/cablekit/types.hpp, src/x.cpp
  if (parts.size() < skip + 1) return std::nullopt;
  return parts[skip];
}

/// Rank of a folder in kLayers (kBelowAll for ""), std::nullopt when it is not a layer.
std::optional<int> rankOf(const std::string& folder) {
  if (folder.empty()) return kBelowAll;
  const auto it = std::find(kLayers.begin(), kLayers.end(), folder);
  if (it == kLayers.end()) return std::nullopt;
  return static_cast<int>(it - kLayers.begin());
}

std::string layerName(int rank) {
  return rank == kBelowAll ? "top level" : kLayers[static_cast<size_t>(rank)];
}

struct Include {
  int line = 0;
  std::string text;  ///< As written, e.g. "cablekit/workspace/grid.hpp".
  fs::path target;   ///< The file it names (resolved against include/ or the including folder).
};

/// The project includes of a file: "cablekit/..." or <cablekit/...> against root/include, other
/// quoted names against the file's folder (those that name no file there are skipped).
std::vector<Include> includesOf(const fs::path& root, const fs::path& file) {
  static const std::regex kInclude(R"(^\s*#\s*include\s*([<"])([^>"]+)[>"])");
  std::vector<Include> out;
  std::ifstream in(file);
  std::string s;
  int line = 0;
  while (std::getline(in, s)) {
    ++line;
    std::smatch m;
    if (!std::regex_search(s, m, kInclude)) continue;
    const std::string name = m[2];
    fs::path target;
    if (name.starts_with("cablekit/"))
      target = root / "include" / name;
    else if (m[1] == "\"" && fs::exists(file.parent_path() / name))
      target = (file.parent_path() / name).lexically_normal();
    else
      continue;
    out.push_back({line, name, target});
  }
  return out;
}

/// Every C++ file under root/include/cablekit and root/src, sorted.
std::vector<fs::path> libraryFiles(const fs::path& root) {
  std::vector<fs::path> files;
  for (const fs::path& dir : {root / "include" / "cablekit", root / "src"}) {
    if (!fs::is_directory(dir)) continue;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
      const std::string ext = e.path().extension().string();
      if (e.is_regular_file() && (ext == ".hpp" || ext == ".h" || ext == ".cpp"))
        files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

/// One line per file in a folder that is no layer and per include of a layer above the file's.
std::vector<std::string> layerViolations(const fs::path& root, int* checked = nullptr) {
  std::vector<std::string> out;
  int n = 0;
  for (const fs::path& file : libraryFiles(root)) {
    const fs::path rel = file.lexically_relative(root);
    if (rel == kUmbrella) continue;
    const std::optional<std::string> folder = folderOf(root, file);
    if (!folder) continue;
    const std::optional<int> rank = rankOf(*folder);
    if (!rank) {
      out.push_back(rel.string() + ": folder '" + *folder + "' is not a layer of the order");
      continue;
    }
    ++n;
    for (const Include& inc : includesOf(root, file)) {
      const std::optional<std::string> tf = folderOf(root, inc.target);
      if (!tf) continue;
      const std::optional<int> tr = rankOf(*tf);
      if (!tr) {
        out.push_back(rel.string() + ":" + std::to_string(inc.line) + ": includes " + inc.text +
                      " of folder '" + *tf + "', which is not a layer of the order");
      } else if (*tr > *rank) {
        out.push_back(rel.string() + ":" + std::to_string(inc.line) + " (" + layerName(*rank) +
                      ") includes " + inc.text + " (" + layerName(*tr) + ", above)");
      }
    }
  }
  if (checked) *checked = n;
  return out;
}

/// Writes text to root/rel, creating folders.
void writeFile(const fs::path& root, const fs::path& rel, const std::string& text) {
  fs::create_directories((root / rel).parent_path());
  std::ofstream(root / rel) << text;
}

}  // namespace

TEST(Layers, NoFileIncludesALayerAboveItsOwn) {
  int checked = 0;
  const std::vector<std::string> v = layerViolations(projectRoot(), &checked);
  for (const std::string& s : v) ADD_FAILURE() << s;
  EXPECT_GT(checked, 50) << "too few files found under " << projectRoot();
}

TEST(Layers, UmbrellaHeaderIncludesEveryHeader) {
  const fs::path root = projectRoot();
  std::set<fs::path> included;
  for (const Include& inc : includesOf(root, root / kUmbrella)) included.insert(inc.target);
  for (const fs::path& file : libraryFiles(root)) {
    const fs::path rel = file.lexically_relative(root);
    if (rel == kUmbrella || !rel.string().starts_with("include/")) continue;
    EXPECT_TRUE(included.count(file.lexically_normal()))
        << kUmbrella.string() << " does not include " << rel.string();
  }
}

TEST(Layers, CheckerFindsSeededViolations) {
  const fs::path root =
      fs::temp_directory_path() / ("cablekit_layers_" + std::to_string(::getpid()));
  fs::remove_all(root);
  writeFile(root, "include/cablekit/types.hpp", "#include <Eigen/Dense>\n");
  writeFile(root, "include/cablekit/workspace/grid.hpp", "#include \"cablekit/types.hpp\"\n");
  writeFile(root, "include/cablekit/indices/power.hpp",
            "// power\n#include \"cablekit/workspace/grid.hpp\"\n");
  writeFile(root, "src/control/detail.hpp", "#include <vector>\n");
  writeFile(root, "src/design/task.cpp", "#include \"../control/detail.hpp\"\n");
  // A layer that may not exist yet in the tree: allowed to include anything below it.
  writeFile(root, "src/device/loop.cpp",
            "#include <cablekit/workspace/grid.hpp>\n#include \"../control/detail.hpp\"\n");
  writeFile(root, "src/extra/odd.cpp", "#include \"cablekit/types.hpp\"\n");
  writeFile(root, "include/cablekit/cablekit.hpp", "#include \"cablekit/device/all.hpp\"\n");
  int checked = 0;
  const std::vector<std::string> v = layerViolations(root, &checked);
  fs::remove_all(root);
  ASSERT_EQ(v.size(), 3u) << ::testing::PrintToString(v);
  EXPECT_EQ(v[0],
            "include/cablekit/indices/power.hpp:2 (indices) includes "
            "cablekit/workspace/grid.hpp (workspace, above)");
  EXPECT_EQ(v[1], "src/design/task.cpp:1 (design) includes ../control/detail.hpp (control, above)");
  EXPECT_EQ(v[2], "src/extra/odd.cpp: folder 'extra' is not a layer of the order");
  EXPECT_EQ(checked, 6);
}
