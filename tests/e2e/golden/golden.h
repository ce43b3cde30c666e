// Golden end-to-end tests: which scenes are rendered, how, and how their files are compared
// with tests/golden/ (tests/golden/README.md). Used by fbgolden and by its own tests.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace fbtrace::golden {

namespace fs = std::filesystem;

/// The command that rewrites goldens; every failure message names it.
inline constexpr const char* kUpdateCommand = "tools/update-goldens";
/// The file of a golden folder that holds its thresholds (never compared).
inline constexpr const char* kThresholdsFile = "thresholds.txt";
/// Embree's device configuration for golden renders: one kernel set on every x86-64 machine.
inline constexpr const char* kEmbreeConfig = "isa=avx2";
/// Render arguments of a scene without a `# golden:` line.
inline const std::vector<std::string> kDefaultArgs = {"--resolution", "48", "32",
                                                      "--samples",    "-1", "1"};

/// A scene the golden tests render: its file and its id (the golden folder under tests/golden).
struct Scene {
    fs::path file;
    std::string id;  // "demo", "shaders/glow", "e2e/formats"
};

/// The id of `scene` (a path under `root`): scenes/X.mi -> X, tests/e2e/scenes/X.mi -> e2e/X.
std::string scene_id(const fs::path& root, const fs::path& scene);
/// True if the file holds a `render` statement (a scene, not an include).
bool is_scene(const fs::path& file);
/// Every scene of `root`/scenes (recursively) and `root`/tests/e2e/scenes, sorted by id.
std::vector<Scene> find_scenes(const fs::path& root);
/// The scene with this id, or nullopt.
std::optional<Scene> find_scene(const fs::path& root, const std::string& id);
/// The golden folder of a scene id.
fs::path golden_dir(const fs::path& root, const std::string& id);
/// Golden folders under `root`/tests/golden whose scene no longer exists.
std::vector<std::string> orphan_golden_ids(const fs::path& root);

/// The fbtrace arguments of a scene (after --outdir, --threads 2 and --quiet): the words of
/// its `# golden: ARGS` line, else kDefaultArgs.
std::vector<std::string> render_args(const fs::path& scene);

/// Renders `scene` into the empty folder `outdir` with `fbtrace`, at --threads 2 and with
/// FBTRACE_EMBREE_CONFIG=kEmbreeConfig. False with fbtrace's messages in `log` on failure.
bool render_scene(const fs::path& fbtrace, const Scene& scene, const fs::path& outdir,
                  std::string& log);

/// Per-file thresholds of a golden folder: largest |actual − expected| of a decoded value.
using Thresholds = std::map<std::string, double>;
/// Reads `file` (one "name max_abs" line per file, # comments); a missing file means none.
/// Nullopt with `error` = "file:line:col: error: …" if malformed.
std::optional<Thresholds> read_thresholds(const fs::path& file, std::string& error);

/// What became of one file.
enum class Verdict {
    kSame,       // byte for byte
    kWithin,     // bytes differ, decoded values within the threshold
    kDifferent,  // beyond the threshold, or a hand-written file's bytes differ
    kMissing,    // a golden the render no longer writes
    kNew,        // a file the render writes without a golden
    kError,      // cannot be compared (unreadable, stale threshold line)
};

/// The comparison of one file.
struct FileResult {
    std::string name;
    Verdict verdict = Verdict::kSame;
    std::string detail;               // how it was compared, figures, errors
    std::vector<fs::path> artifacts;  // actual, expected and difference images left behind
};

/// Compares every file of `actual` with `expected` (thresholds.txt excluded). Hand-written
/// formats must match byte for byte unless thresholds.txt lists the file; formats whose bytes
/// OpenImageIO writes (FormatDesc::library_bytes) and listed files are compared by decoded
/// values (threshold 0 unless listed). If `failures` is not empty, each differing file leaves
/// <stem>.actual.<ext>, <stem>.expected.<ext> and <stem>.diff.png there.
std::vector<FileResult> compare_folders(const fs::path& actual, const fs::path& expected,
                                        const Thresholds& thresholds, const fs::path& failures);

/// True if every result is kSame or kWithin.
bool all_pass(const std::vector<FileResult>& results);
/// One line per file ("ok", "within", "DIFFERENT" …) with its details.
std::string describe(const std::vector<FileResult>& results);

/// Renders the scene `id` and compares its files with its goldens; failures go under
/// `failures`/id. Prints what it did to `report`. False if anything differs or fails.
bool check_scene(const fs::path& root, const fs::path& fbtrace, const fs::path& failures,
                 const std::string& id, std::string& report);

/// Renders the scene `id` and rewrites its golden folder: new and differing files are copied,
/// goldens no longer written are removed, files that pass are left untouched. Appends one
/// line per changed file to `report`. False on a render or I/O failure.
bool update_scene(const fs::path& root, const fs::path& fbtrace, const std::string& id,
                  std::string& report);

/// Checks that `registered` (the scene ids ctest knows) equals the scenes found now, that each
/// has a golden folder and that no golden folder is orphaned. False with reasons in `report`.
bool check_inventory(const fs::path& root, const std::vector<std::string>& registered,
                     std::string& report);

}  // namespace fbtrace::golden
