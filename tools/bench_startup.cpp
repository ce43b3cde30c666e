// fbbench --startup: how long each tool takes to start and finish a trivial job, in fresh
// processes, beside the start of a C program that does nothing (build/fbbench-true). The
// OpenImageIO-backed cases (an exr render, fbinfo of an exr) load libfbtrace_oiio.so; the
// others must not (issue 13: at most 40 ms each).
#include "tools/bench_startup.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace fbtrace::bench {
namespace {

namespace fs = std::filesystem;

/// One timed command: its name in the table and its argv (argv[0] a path).
struct Case {
    std::string name;
    std::vector<std::string> argv;
};

/// An 8 × 8 render of a plane writing `outputs` (output statements).
std::string scene(const std::string& outputs) {
    return "options \"opt\"\n  samples 0 0\nend options\n"
           "light \"l\" \"mib_light_infinite\" ( \"color\" 1 1 1 ) direction 0 0 -1 end light\n"
           "instance \"l_i\" \"l\" end instance\n"
           "material \"m\" \"mib_illum_lambert\" ( \"diffuse\" 0.5 0.6 0.7 ) end material\n"
           "camera \"cam\"\n" +
           outputs +
           "  focal 1 aperture 1 aspect 1 resolution 8 8\nend camera\n"
           "instance \"cam_i\" \"cam\" end instance\n"
           "object \"plane\" group -20 -20 -5  20 -20 -5  20 20 -5  -20 20 -5 "
           "v 0 v 1 v 2 v 3 c 0 1 2 3 end group end object\n"
           "instance \"plane_i\" \"plane\" material \"m\" end instance\n"
           "instgroup \"root\" \"cam_i\" \"l_i\" \"plane_i\" end instgroup\n"
           "render \"root\" \"cam_i\" \"opt\"\n";
}

void write_file(const fs::path& p, const std::string& text) {
    std::ofstream(p) << text;
}

std::vector<Case> cases(const fs::path& bin, const fs::path& dir) {
    write_file(dir / "ct.mi", scene("  output \"rgba\" \"ct\" \"a.ct\"\n"
                                    "  output \"rgba\" \"ct\" \"b.ct\"\n"));
    write_file(dir / "exr.mi", scene("  output \"rgba\" \"exr\" \"a.exr\"\n"));
    const std::string out = dir.string();
    const auto tool = [&](const char* name) { return (bin / name).string(); };
    return {
        {"trivial C program (fbbench-true)", {tool("fbbench-true")}},
        {"fbtrace --version", {tool("fbtrace"), "--version"}},
        {"fbtrace 8x8 ct render",
         {tool("fbtrace"), (dir / "ct.mi").string(), "--quiet", "--threads", "1", "--outdir", out}},
        {"fbinfo a.ct", {tool("fbinfo"), (dir / "a.ct").string()}},
        {"fbdiff a.ct b.ct", {tool("fbdiff"), (dir / "a.ct").string(), (dir / "b.ct").string()}},
        {"fbtrace 8x8 exr render (module)",
         {tool("fbtrace"), (dir / "exr.mi").string(), "--quiet", "--threads", "1", "--outdir",
          out}},
        {"fbinfo a.exr (module)", {tool("fbinfo"), (dir / "a.exr").string()}},
    };
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2;
}

}  // namespace

FreshRun run_fresh(const fs::path& launcher, const std::vector<std::string>& argv) {
    FreshRun r;
    std::string command = launcher.string() + " --spawn";
    for (const std::string& a : argv) {
        if (a.find('\'') != std::string::npos) return r;  // the words are quoted for the shell
        command += " '" + a + "'";
    }
    FILE* pipe = popen(command.c_str(), "r");
    if (!pipe) return r;
    int status = -1;
    const int got = std::fscanf(pipe, "%lf %ld %d", &r.ms, &r.peak_kb, &status);
    r.ok = pclose(pipe) == 0 && got == 3 && status == 0;
    return r;
}

int startup(const fs::path& dir, const fs::path& self, int runs) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    const fs::path bin = fs::canonical(self).parent_path();
    const std::vector<Case> all = cases(bin, dir);
    const fs::path launcher = bin / "fbbench-true";
    std::printf("start-up, %d fresh processes each (forked by fbbench-true --spawn), in %s\n", runs,
                dir.string().c_str());
    std::printf("%-34s %9s %9s %8s %9s\n", "case", "best ms", "median", "x trivial", "peak MB");
    double trivial = 0;
    int failed = 0;
    for (const Case& c : all) {
        run_fresh(launcher,
                  c.argv);  // the renders write the files the later cases read; page cache warm
        std::vector<double> ms;
        long peak_kb = 0;
        bool ok = true;
        for (int i = 0; i < runs; ++i) {
            const FreshRun r = run_fresh(launcher, c.argv);
            ok = ok && r.ok;
            ms.push_back(r.ms);
            peak_kb = std::max(peak_kb, r.peak_kb);
        }
        const double med = median(ms);
        if (trivial == 0) trivial = med;
        std::printf("%-34s %9.2f %9.2f %8.1f %9.1f%s\n", c.name.c_str(),
                    *std::min_element(ms.begin(), ms.end()), med, med / trivial,
                    static_cast<double>(peak_kb) / 1024, ok ? "" : "  FAILED (exit code)");
        failed += ok ? 0 : 1;
    }
    std::printf("target: fbtrace --version, the ct render, fbinfo and fbdiff at most 40 ms\n");
    return failed ? 1 : 0;
}

}  // namespace fbtrace::bench
