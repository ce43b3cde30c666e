// Golden end-to-end tests: scene discovery, rendering, comparison and updates.
#include "tests/e2e/golden/golden.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>

#include "output/formats/format.h"
#include "tools/image_diff.h"
#include "tools/image_io.h"

extern char** environ;

namespace fbtrace::golden {
namespace {

std::optional<std::vector<std::uint8_t>> read_file(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    if (!in) return std::nullopt;
    return std::vector<std::uint8_t>((std::istreambuf_iterator<char>(in)), {});
}

std::string read_text(const fs::path& p) {
    auto bytes = read_file(p);
    return bytes ? std::string(bytes->begin(), bytes->end()) : std::string();
}

/// Words of a line, split on blanks.
std::vector<std::string> words(const std::string& line) {
    std::istringstream in(line);
    std::vector<std::string> w;
    for (std::string s; in >> s;)
        w.push_back(s);
    return w;
}

/// A fresh folder under the system's temporary folder, removed when destroyed.
class WorkDir {
  public:
    WorkDir() {
        std::string templ = (fs::temp_directory_path() / "fbgolden-XXXXXX").string();
        if (mkdtemp(templ.data())) path_ = templ;
    }
    ~WorkDir() {
        std::error_code ec;
        if (!path_.empty()) fs::remove_all(path_, ec);
    }
    WorkDir(const WorkDir&) = delete;
    WorkDir& operator=(const WorkDir&) = delete;
    bool ok() const { return !path_.empty(); }
    const fs::path& path() const { return path_; }

  private:
    fs::path path_;
};

/// Every regular file under `dir`, as paths relative to it; thresholds.txt at the top left out.
std::set<std::string> files_under(const fs::path& dir) {
    std::set<std::string> names;
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return names;
    for (auto it = fs::recursive_directory_iterator(dir, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (!it->is_regular_file(ec)) continue;
        const std::string rel = it->path().lexically_relative(dir).generic_string();
        if (rel != kThresholdsFile) names.insert(rel);
    }
    return names;
}

/// Copies `from` to `to` through a temporary name beside `to`, creating its folder.
bool install_file(const fs::path& from, const fs::path& to, std::string& error) {
    std::error_code ec;
    fs::create_directories(to.parent_path(), ec);
    fs::path tmp = to;
    tmp += ".fbgolden-tmp";
    if (!ec) fs::copy_file(from, tmp, fs::copy_options::overwrite_existing, ec);
    if (!ec) fs::rename(tmp, to, ec);
    if (ec) {
        error = to.string() + ": cannot write: " + ec.message();
        fs::remove(tmp, ec);
        return false;
    }
    return true;
}

/// "x.ct" with `tag` "actual" -> "x.actual.ct" (in the same relative folder).
fs::path tagged_name(const std::string& name, const std::string& tag, const std::string& ext) {
    const fs::path p(name);
    return p.parent_path() / (p.stem().string() + "." + tag + ext);
}

/// Leaves actual, expected and (when both decode) difference images of `name` in `failures`.
void leave_artifacts(FileResult& r, const fs::path& actual, const fs::path& expected,
                     const fs::path& failures) {
    if (failures.empty()) return;
    const std::string ext = fs::path(r.name).extension().string();
    std::string error;
    for (const auto& [dir, tag] : {std::pair{actual, "actual"}, std::pair{expected, "expected"}}) {
        const fs::path from = dir / r.name;
        const fs::path to = failures / tagged_name(r.name, tag, ext);
        if (fs::exists(from) && install_file(from, to, error)) r.artifacts.push_back(to);
    }
    auto a = tools::load_image(actual / r.name, error);
    auto e = a ? tools::load_image(expected / r.name, error) : std::nullopt;
    if (!a || !e) return;
    auto picture = tools::difference_image(a->image, e->image, error);
    const output::FormatDesc* png = output::find_format("png");
    const fs::path to = failures / tagged_name(r.name, "diff", ".png");
    if (picture && png && tools::save_image(to, *png, *picture, {}, error))
        r.artifacts.push_back(to);
}

/// The first offset where two byte strings differ.
std::size_t first_difference(const std::vector<std::uint8_t>& a,
                             const std::vector<std::uint8_t>& b) {
    const std::size_t n = std::min(a.size(), b.size());
    std::size_t i = 0;
    while (i < n && a[i] == b[i])
        ++i;
    return i;
}

/// Decoded comparison of one file within `threshold`: every image it holds (each layer of a
/// multi-buffer file: exr, iff with depth), layer by layer.
void compare_decoded(FileResult& r, const fs::path& actual, const fs::path& expected,
                     double threshold, const std::string& why) {
    std::string error;
    auto a = tools::load_file(actual / r.name, error);
    auto e = a ? tools::load_file(expected / r.name, error) : std::nullopt;
    if (a && e && a->layers.size() != e->layers.size())
        error = r.name + ": " + std::to_string(a->layers.size()) + " images, expected " +
                std::to_string(e->layers.size());
    std::vector<tools::ImageDiff> diffs;
    for (std::size_t i = 0; a && e && error.empty() && i < a->layers.size(); ++i) {
        auto diff = tools::diff_images(a->layers[i].image, e->layers[i].image, threshold, error);
        if (diff) diffs.push_back(std::move(*diff));
    }
    if (!error.empty() || !a || !e) {
        r.verdict = Verdict::kError;
        r.detail = error;
        return;
    }
    double largest = 0;
    bool within = true;
    for (const tools::ImageDiff& d : diffs) {
        largest = std::max(largest, d.max_abs());
        within = within && d.within();
    }
    char head[160];
    std::snprintf(head, sizeof head, "%s: decoded values, largest difference %.6g, threshold %.6g",
                  why.c_str(), largest, threshold);
    r.detail = head;
    if (within) {
        r.verdict = Verdict::kWithin;
        return;
    }
    r.verdict = Verdict::kDifferent;
    for (std::size_t i = 0; i < diffs.size(); ++i) {
        if (diffs[i].within()) continue;
        if (diffs.size() > 1) r.detail += "\nlayer \"" + a->layers[i].label + "\":";
        r.detail += "\n" + tools::format_diff(diffs[i]);
    }
}

/// Compares one file present on both sides.
FileResult compare_file(const std::string& name, const fs::path& actual, const fs::path& expected,
                        const Thresholds& thresholds) {
    FileResult r{name, Verdict::kSame, "bytes", {}};
    const auto a = read_file(actual / name), e = read_file(expected / name);
    if (!a || !e) {
        r.verdict = Verdict::kError;
        r.detail = (a ? expected : actual).string() + "/" + name + ": cannot read";
        return r;
    }
    if (*a == *e) return r;
    const output::FormatDesc* f = output::detect_format(*e, (expected / name).string());
    const std::string kw = f ? std::string(f->keyword) : std::string("unknown format");
    const auto listed = thresholds.find(name);
    if (listed != thresholds.end()) {
        compare_decoded(r, actual, expected, listed->second,
                        kw + ", threshold from " + std::string(kThresholdsFile));
    } else if (f && f->library_bytes) {
        compare_decoded(r, actual, expected, 0.0, kw + " (bytes from OpenImageIO)");
    } else {
        r.verdict = Verdict::kDifferent;
        r.detail = "hand-written " + kw + ": bytes differ from offset " +
                   std::to_string(first_difference(*a, *e)) + " (sizes " +
                   std::to_string(a->size()) + " and " + std::to_string(e->size()) + ")";
        FileResult figures = r;
        compare_decoded(figures, actual, expected, 0.0, "figures");
        if (figures.verdict != Verdict::kError) r.detail += "\n" + figures.detail;
    }
    return r;
}

const char* verdict_word(Verdict v) {
    static const std::map<Verdict, const char*> kWords = {{Verdict::kSame, "ok"},
                                                          {Verdict::kWithin, "within"},
                                                          {Verdict::kDifferent, "DIFFERENT"},
                                                          {Verdict::kMissing, "MISSING"},
                                                          {Verdict::kNew, "NEW"},
                                                          {Verdict::kError, "ERROR"}};
    return kWords.at(v);
}

std::string indent(const std::string& text) {
    std::string out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);)
        out += "      " + line + "\n";
    return out;
}

/// A scene rendered for its goldens: the folder of its files and its golden thresholds.
struct Rendered {
    fs::path out;
    Thresholds thresholds;
};

/// Finds scene `id`, reads its thresholds and renders it into `work`/out; nullopt with the
/// reason in `report` on failure.
std::optional<Rendered> render_for_goldens(const fs::path& root, const fs::path& fbtrace,
                                           const std::string& id, const WorkDir& work,
                                           std::string& report) {
    const auto scene = find_scene(root, id);
    if (!scene) {
        report += "golden " + id + ": no scene with this id under scenes/ or tests/e2e/scenes/ " +
                  "(re-run cmake to refresh the test list)\n";
        return std::nullopt;
    }
    std::string error;
    auto thresholds = read_thresholds(golden_dir(root, id) / kThresholdsFile, error);
    if (!thresholds) {
        report += error + "\n";
        return std::nullopt;
    }
    Rendered r{work.path() / "out", std::move(*thresholds)};
    std::error_code ec;
    if (!work.ok() || !fs::create_directory(r.out, ec)) {
        report += "golden " + id + ": cannot make a temporary folder\n";
        return std::nullopt;
    }
    std::string log;
    if (!render_scene(fbtrace, *scene, r.out, log)) {
        report += "golden " + id + ": render failed: " + log;
        return std::nullopt;
    }
    return r;
}

}  // namespace

std::string scene_id(const fs::path& root, const fs::path& scene) {
    std::string rel = scene.lexically_relative(root).generic_string();
    static const std::pair<std::string, std::string> kPrefixes[] = {{"scenes/", ""},
                                                                    {"tests/e2e/scenes/", "e2e/"}};
    for (const auto& [prefix, replacement] : kPrefixes)
        if (rel.rfind(prefix, 0) == 0) {
            rel = replacement + rel.substr(prefix.size());
            break;
        }
    if (rel.size() > 3 && rel.ends_with(".mi")) rel.resize(rel.size() - 3);
    return rel;
}

bool is_scene(const fs::path& file) {
    std::istringstream in(read_text(file));
    for (std::string line; std::getline(in, line);) {
        const auto w = words(line);
        if (!w.empty() && w[0] == "render") return true;
    }
    return false;
}

std::vector<Scene> find_scenes(const fs::path& root) {
    std::vector<Scene> scenes;
    std::error_code ec;
    for (const fs::path& dir : {root / "scenes", root / "tests/e2e/scenes"}) {
        if (!fs::is_directory(dir, ec)) continue;
        const bool recursive = dir.filename() == "scenes" && dir.parent_path() == root;
        auto consider = [&](const fs::directory_entry& e) {
            if (e.is_regular_file(ec) && e.path().extension() == ".mi" && is_scene(e.path()))
                scenes.push_back({e.path(), scene_id(root, e.path())});
        };
        if (recursive) {
            for (auto it = fs::recursive_directory_iterator(dir, ec);
                 !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
                consider(*it);
        } else {
            for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator();
                 it.increment(ec))
                consider(*it);
        }
    }
    std::sort(scenes.begin(), scenes.end(),
              [](const Scene& a, const Scene& b) { return a.id < b.id; });
    return scenes;
}

std::optional<Scene> find_scene(const fs::path& root, const std::string& id) {
    for (Scene& s : find_scenes(root))
        if (s.id == id) return s;
    return std::nullopt;
}

fs::path golden_dir(const fs::path& root, const std::string& id) {
    return root / "tests/golden" / id;
}

std::vector<std::string> orphan_golden_ids(const fs::path& root) {
    std::set<std::string> known;
    for (const Scene& s : find_scenes(root))
        known.insert(s.id);
    const fs::path base = root / "tests/golden";
    std::set<std::string> orphans;
    std::error_code ec;
    if (!fs::is_directory(base, ec)) return {};
    for (auto it = fs::recursive_directory_iterator(base, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (!it->is_regular_file(ec) || it->path().parent_path() == base) continue;
        // The golden folder holding this file is the longest known id that contains it.
        fs::path dir = it->path().parent_path();
        std::string id = dir.lexically_relative(base).generic_string();
        bool owned = false;
        for (fs::path d = dir; d != base && !owned; d = d.parent_path())
            owned = known.count(d.lexically_relative(base).generic_string()) > 0;
        if (!owned) orphans.insert(id);
    }
    return {orphans.begin(), orphans.end()};
}

std::vector<std::string> render_args(const fs::path& scene) {
    std::istringstream in(read_text(scene));
    for (std::string line; std::getline(in, line);) {
        const auto w = words(line);
        if (w.size() >= 2 && w[0] == "#" && w[1] == "golden:") return {w.begin() + 2, w.end()};
    }
    return kDefaultArgs;
}

bool render_scene(const fs::path& fbtrace, const Scene& scene, const fs::path& outdir,
                  std::string& log) {
    std::vector<std::string> args = {fbtrace.string(), scene.file.string(), "--outdir",
                                     outdir.string(),  "--threads",         "2",
                                     "--quiet"};
    for (const std::string& a : render_args(scene.file))
        args.push_back(a);
    std::vector<char*> argv;
    for (std::string& a : args)
        argv.push_back(a.data());
    argv.push_back(nullptr);

    // The child's environment: ours, with FBTRACE_EMBREE_CONFIG pinned.
    std::vector<std::string> env_strings;
    for (char** e = environ; *e; ++e)
        if (std::strncmp(*e, "FBTRACE_EMBREE_CONFIG=", 22) != 0) env_strings.emplace_back(*e);
    env_strings.push_back(std::string("FBTRACE_EMBREE_CONFIG=") + kEmbreeConfig);
    std::vector<char*> envp;
    for (std::string& e : env_strings)
        envp.push_back(e.data());
    envp.push_back(nullptr);

    const fs::path log_file = outdir.parent_path() / (outdir.filename().string() + ".log");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                     0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), envp.data());
    posix_spawn_file_actions_destroy(&actions);
    std::string command;
    for (const std::string& a : args)
        command += (command.empty() ? "" : " ") + a;
    if (rc != 0) {
        log = command + ": cannot start: " + std::strerror(rc);
        return false;
    }
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    log = read_text(log_file);
    std::error_code ec;
    fs::remove(log_file, ec);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return true;
    log = "FBTRACE_EMBREE_CONFIG=" + std::string(kEmbreeConfig) + " " + command + " failed (" +
          (WIFEXITED(status) ? "exit " + std::to_string(WEXITSTATUS(status)) : "killed") + "):\n" +
          log;
    return false;
}

std::optional<Thresholds> read_thresholds(const fs::path& file, std::string& error) {
    Thresholds t;
    std::error_code ec;
    if (!fs::exists(file, ec)) return t;
    std::istringstream in(read_text(file));
    int line_no = 0;
    for (std::string line; std::getline(in, line);) {
        ++line_no;
        const std::string content = line.substr(0, line.find('#'));
        const auto w = words(content);
        if (w.empty()) continue;
        auto fail = [&](const std::string& word, const std::string& what) {
            const std::size_t col = word.empty() ? content.size() : content.find(word);
            error = file.string() + ":" + std::to_string(line_no) + ":" + std::to_string(col + 1) +
                    ": error: " + what;
            return std::nullopt;
        };
        if (w.size() != 2) return fail(w.size() > 2 ? w[2] : "", "expected \"file max_abs\"");
        char* end = nullptr;
        const double v = std::strtod(w[1].c_str(), &end);
        if (*end || !(v >= 0) || v == INFINITY)
            return fail(w[1], "expected a finite number >= 0, got \"" + w[1] + "\"");
        if (!t.emplace(w[0], v).second) return fail(w[0], "\"" + w[0] + "\" listed twice");
    }
    return t;
}

std::vector<FileResult> compare_folders(const fs::path& actual, const fs::path& expected,
                                        const Thresholds& thresholds, const fs::path& failures) {
    const std::set<std::string> have = files_under(actual), want = files_under(expected);
    std::set<std::string> all = have;
    all.insert(want.begin(), want.end());
    std::vector<FileResult> results;
    for (const std::string& name : all) {
        FileResult r;
        if (!want.count(name)) {
            r = {name, Verdict::kNew, "written by the render, no golden", {}};
        } else if (!have.count(name)) {
            r = {name, Verdict::kMissing, "a golden the render no longer writes", {}};
        } else {
            r = compare_file(name, actual, expected, thresholds);
        }
        if (r.verdict == Verdict::kDifferent || r.verdict == Verdict::kError ||
            r.verdict == Verdict::kNew)
            leave_artifacts(r, actual, expected, failures);
        results.push_back(std::move(r));
    }
    for (const auto& [name, value] : thresholds)
        if (!all.count(name))
            results.push_back({name,
                               Verdict::kError,
                               std::string(kThresholdsFile) + " lists a file neither side has",
                               {}});
    return results;
}

bool all_pass(const std::vector<FileResult>& results) {
    return std::all_of(results.begin(), results.end(), [](const FileResult& r) {
        return r.verdict == Verdict::kSame || r.verdict == Verdict::kWithin;
    });
}

std::string describe(const std::vector<FileResult>& results) {
    std::string s;
    for (const FileResult& r : results) {
        char head[64];
        std::snprintf(head, sizeof head, "  %-9s ", verdict_word(r.verdict));
        const auto nl = r.detail.find('\n');
        s += head + r.name + " (" + r.detail.substr(0, nl) + ")\n";
        if (nl != std::string::npos) s += indent(r.detail.substr(nl + 1));
        static const char* kRoles[] = {"actual:  ", "expected:", "diff:    "};
        for (const fs::path& p : r.artifacts) {
            const std::string fname = p.filename().string();
            const int role = fname.find(".actual") != std::string::npos     ? 0
                             : fname.find(".expected") != std::string::npos ? 1
                                                                            : 2;
            s += std::string("      ") + kRoles[role] + " " + p.string() + "\n";
        }
    }
    return s;
}

bool check_scene(const fs::path& root, const fs::path& fbtrace, const fs::path& failures,
                 const std::string& id, std::string& report) {
    const fs::path gdir = golden_dir(root, id);
    std::error_code ec;
    if (const auto scene = find_scene(root, id); scene && !fs::is_directory(gdir, ec)) {
        report += "golden " + id + ": " + scene->file.string() + " has no goldens (" +
                  gdir.string() + " is missing): run " + kUpdateCommand +
                  ", review the files it writes and commit them\n";
        return false;
    }
    WorkDir work;
    const auto rendered = render_for_goldens(root, fbtrace, id, work, report);
    if (!rendered) return false;
    const fs::path fail_dir = failures / id;
    fs::remove_all(fail_dir, ec);
    const auto results = compare_folders(rendered->out, gdir, rendered->thresholds, fail_dir);
    const bool pass = all_pass(results);
    report += "golden " + id + ": " + std::to_string(results.size()) + " files, " +
              (pass ? "all match" : "FAILED") + "\n" + describe(results);
    if (pass) {
        fs::remove_all(fail_dir, ec);
    } else {
        report += "If the change is intended, run " + std::string(kUpdateCommand) +
                  " and commit the new goldens (tests/golden/README.md).\n";
    }
    return pass;
}

bool update_scene(const fs::path& root, const fs::path& fbtrace, const std::string& id,
                  std::string& report) {
    WorkDir work;
    const auto rendered = render_for_goldens(root, fbtrace, id, work, report);
    if (!rendered) return false;
    const fs::path gdir = golden_dir(root, id), &out = rendered->out;
    std::error_code ec;
    std::string error;
    fs::create_directories(gdir, ec);
    bool ok = true;
    std::size_t changed = 0;
    for (const FileResult& r : compare_folders(out, gdir, rendered->thresholds, {})) {
        const fs::path golden = gdir / r.name;
        if (r.verdict == Verdict::kSame || r.verdict == Verdict::kWithin) continue;
        ++changed;
        if (r.verdict == Verdict::kMissing) {
            fs::remove(golden, ec);
            report += "  removed  " + golden.string() + "\n";
        } else if (!fs::exists(out / r.name, ec)) {
            report += "  warning  " + (gdir / kThresholdsFile).string() + ": " + r.name + ": " +
                      r.detail + " (remove the line)\n";
        } else if (install_file(out / r.name, golden, error)) {
            report += std::string(r.verdict == Verdict::kNew ? "  new      " : "  changed  ") +
                      golden.string() + "\n";
        } else {
            report += "  error    " + error + "\n";
            ok = false;
        }
    }
    if (changed == 0) report += "  unchanged " + gdir.string() + "\n";
    return ok;
}

bool check_inventory(const fs::path& root, const std::vector<std::string>& registered,
                     std::string& report) {
    std::set<std::string> found, known(registered.begin(), registered.end());
    bool ok = true;
    std::error_code ec;
    for (const Scene& s : find_scenes(root)) {
        found.insert(s.id);
        if (!known.count(s.id)) {
            report += s.file.string() + ": a scene ctest does not know: re-run cmake\n";
            ok = false;
        }
        if (!fs::is_directory(golden_dir(root, s.id), ec)) {
            report += s.file.string() + ": no goldens: run " + kUpdateCommand + "\n";
            ok = false;
        }
    }
    for (const std::string& id : known)
        if (!found.count(id)) {
            report += id + ": registered with ctest but no longer a scene: re-run cmake\n";
            ok = false;
        }
    for (const std::string& id : orphan_golden_ids(root)) {
        report += golden_dir(root, id).string() + ": goldens without a scene: run " +
                  kUpdateCommand + " (it removes them)\n";
        ok = false;
    }
    if (ok) report += std::to_string(found.size()) + " scenes, each with goldens\n";
    return ok;
}

}  // namespace fbtrace::golden
