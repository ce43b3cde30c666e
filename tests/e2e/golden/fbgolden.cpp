// fbgolden: the golden end-to-end test runner (tests/golden/README.md).
//   fbgolden check --root SRC --fbtrace BIN --failures DIR ID    one scene against its goldens
//   fbgolden update --root SRC --fbtrace BIN [ID...]             rewrite goldens (all: prune too)
//   fbgolden inventory --root SRC [ID...]                        ctest's scene list is complete
//   fbgolden list --root SRC                                     the scene ids
// Exit 0 pass, 1 a difference or failed render, 2 bad usage.
#include <cstdio>
#include <string>
#include <vector>

#include "tests/e2e/golden/golden.h"

namespace {

int usage() {
    std::fprintf(stderr,
                 "usage: fbgolden check --root SRC --fbtrace BIN --failures DIR ID\n"
                 "       fbgolden update --root SRC --fbtrace BIN [ID...]\n"
                 "       fbgolden inventory --root SRC [ID...]\n"
                 "       fbgolden list --root SRC\n");
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    namespace g = fbtrace::golden;
    if (argc < 2) return usage();
    const std::string command = argv[1];
    g::fs::path root, fbtrace, failures;
    std::vector<std::string> ids;
    for (int i = 2; i < argc; ++i) {
        const std::string a = argv[i];
        g::fs::path* option = a == "--root"       ? &root
                              : a == "--fbtrace"  ? &fbtrace
                              : a == "--failures" ? &failures
                                                  : nullptr;
        if (option) {
            if (i + 1 >= argc) return usage();
            *option = argv[++i];
        } else {
            ids.push_back(a);
        }
    }
    if (root.empty()) return usage();
    std::string report;
    bool ok = false;
    if (command == "check") {
        if (fbtrace.empty() || failures.empty() || ids.size() != 1) return usage();
        ok = g::check_scene(root, fbtrace, failures, ids[0], report);
    } else if (command == "update") {
        if (fbtrace.empty()) return usage();
        const bool everything = ids.empty();
        if (everything)
            for (const g::Scene& s : g::find_scenes(root))
                ids.push_back(s.id);
        ok = true;
        for (const std::string& id : ids) {
            std::printf("%s\n", id.c_str());
            std::string lines;
            ok = g::update_scene(root, fbtrace, id, lines) && ok;
            std::fputs(lines.c_str(), stdout);
            std::fflush(stdout);
        }
        if (everything) {
            for (const std::string& id : g::orphan_golden_ids(root)) {
                std::error_code ec;
                g::fs::remove_all(g::golden_dir(root, id), ec);
                report += "removed " + g::golden_dir(root, id).string() + " (no scene)\n";
            }
        }
    } else if (command == "inventory") {
        ok = g::check_inventory(root, ids, report);
    } else if (command == "list") {
        for (const g::Scene& s : g::find_scenes(root))
            report += s.id + "\n";
        ok = true;
    } else {
        return usage();
    }
    std::fputs(report.c_str(), ok ? stdout : stderr);
    return ok ? 0 : 1;
}
