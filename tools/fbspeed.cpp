// fbspeed: speed against error. Renders the benchmark scenes at sample settings from
// `samples -2 0` to `samples 3 3`, fixed and adaptive, with each pixel filter; measures the
// render time and every buffer's error against a `samples 4 4` reference with the same filter;
// writes a Markdown report with the table, the fitted convergence slopes and the best setting
// per time budget, a CSV, and a gnuplot script for the log-log plot (tools/speed-vs-error runs
// it all and regenerates docs/speed-vs-error.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "renderer/session.h"
#include "tools/mesh_gen.h"

namespace {

namespace fs = std::filesystem;
using fbtrace::Diagnostics;
using fbtrace::fb::BufferId;
using fbtrace::fb::Interp;

std::string scene_text(const std::string& mesh, const std::string& filter) {
    return "options \"opt\"\n  samples 0 0\n  contrast 0.05 0.05 0.05 0.05\n  jitter 1\n"
           "  filter " +
           filter +
           "\nend options\n"
           "light \"key\" \"mib_light_point\" ( \"color\" 1 1 1, \"shadow\" on ) origin 0 0 0 end "
           "light\n"
           "instance \"key_i\" \"key\" transform 1 0 0 0 0 1 0 0 0 0 1 0 -3 -4 -2 1 end instance\n"
           "material \"red\" \"mib_illum_phong\" ( \"ambient\" 0.05 0.05 0.05, \"ambience\" 1 1 "
           "1,\n"
           "    \"diffuse\" 0.7 0.2 0.2, \"specular\" 0.4 0.4 0.4, \"exponent\" 30 ) end material\n"
           "material \"grey\" \"mib_illum_lambert\" ( \"diffuse\" 0.6 0.6 0.6 ) end material\n"
           "camera \"cam\"\n"
           "  output \"+rgba\" \"null\" \"c\"\n  output \"-z\" \"null\" \"z\"\n"
           "  output \"+n\" \"null\" \"n\"\n  output \"-tag\" \"null\" \"t\"\n"
           "  output \"coverage\" \"null\" \"v\"\n"
           "  focal 1 aperture 1 aspect 1.3333333 resolution 640 480\nend camera\n"
           "instance \"cam_i\" \"cam\" transform 1 0 0 0 0 1 0 0 0 0 1 0 0 -0.2 -2.6 1 end "
           "instance\n"
           "object \"blob\" tag 2 file \"" +
           mesh +
           "\" end object\n"
           "instance \"blob_i\" \"blob\" material \"red\" end instance\n"
           "object \"floor\" tag 1 group -20 -1.1 20  20 -1.1 20  20 -1.1 -20  -20 -1.1 -20 "
           "v 0 v 1 v 2 v 3 c 0 1 2 3 end group end object\n"
           "instance \"floor_i\" \"floor\" material \"grey\" end instance\n"
           "instgroup \"root\" \"cam_i\" \"key_i\" \"blob_i\" \"floor_i\" end instgroup\n"
           "render \"root\" \"cam_i\" \"opt\"\n";
}

struct Errors {
    double rgba_rmse = 0, z_rel = 0, n_deg = 0, label_rate = 0, coverage = 0;
};

Errors compare(const fbtrace::fb::FrameBufferSet& a, const fbtrace::fb::FrameBufferSet& r) {
    Errors e;
    const auto& ca = a.find(BufferId::kRgba, Interp::kInterpolate)->values;
    const auto& cr = r.find(BufferId::kRgba, Interp::kInterpolate)->values;
    double s = 0;
    for (std::size_t i = 0; i < ca.size(); ++i)
        s += (ca[i] - cr[i]) * double(ca[i] - cr[i]);
    e.rgba_rmse = std::sqrt(s / ca.size());
    const auto& za = a.find(BufferId::kZ, Interp::kLast)->values;
    const auto& zr = r.find(BufferId::kZ, Interp::kLast)->values;
    const auto& na = a.find(BufferId::kN, Interp::kInterpolate)->values;
    const auto& nr = r.find(BufferId::kN, Interp::kInterpolate)->values;
    const auto& ta = a.find(BufferId::kTag, Interp::kLast)->labels;
    const auto& tr = r.find(BufferId::kTag, Interp::kLast)->labels;
    const auto& va = a.find(BufferId::kCoverage, Interp::kLast)->values;
    const auto& vr = r.find(BufferId::kCoverage, Interp::kLast)->values;
    double zs = 0, ns = 0, vs = 0;
    std::size_t zn = 0, nn = 0, mismatches = 0;
    for (std::size_t p = 0; p < za.size(); ++p) {
        if (za[p] > 0 && zr[p] > 0) {
            zs += std::fabs(za[p] - zr[p]) / zr[p];
            ++zn;
        }
        const float* x = &na[3 * p];
        const float* y = &nr[3 * p];
        const double lx = std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
        const double ly = std::sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2]);
        if (lx > 0 && ly > 0) {
            const double c =
                std::clamp((x[0] * y[0] + x[1] * y[1] + x[2] * y[2]) / (lx * ly), -1.0, 1.0);
            ns += std::acos(c) * 180 / 3.14159265358979323846;
            ++nn;
        }
        mismatches += ta[p] != tr[p];
        vs += std::fabs(va[p] - vr[p]);
    }
    e.z_rel = zn ? zs / zn : 0;
    e.n_deg = nn ? ns / nn : 0;
    e.label_rate = double(mismatches) / za.size();
    e.coverage = vs / za.size();
    return e;
}

struct Row {
    std::string scene, filter, family;
    int min, max;
    double seconds, spp;
    Errors e;
};

bool render(const fs::path& scene, int min, int max, int repeats,
            fbtrace::render::SessionReport& out) {
    for (int r = 0; r < repeats; ++r) {
        fbtrace::render::SessionOptions options;
        options.samples = {min, max};
        options.keep_buffers = true;
        Diagnostics diags;
        fbtrace::render::SessionReport report;
        if (fbtrace::render::run_session(scene, options, diags, &report) !=
            fbtrace::render::ExitCode::kOk) {
            std::fprintf(stderr, "%s", diags.format().c_str());
            return false;
        }
        if (r == 0 || report.frames[0].stats.seconds < out.frames[0].stats.seconds)
            out = std::move(report);
    }
    return true;
}

// Least-squares slope of log(y) against log(x).
double slope(const std::vector<double>& x, const std::vector<double>& y) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    const double n = static_cast<double>(x.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
        const double lx = std::log(x[i]), ly = std::log(std::max(y[i], 1e-12));
        sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly;
    }
    return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

// Reads the CSV a full run wrote and compares every error figure of `rows` with its row there
// (same scene, filter, family and setting): errors are deterministic, so they must agree to the
// CSV's six significant digits. Times are not compared (they are the machine's noise).
int check_rows(const std::vector<Row>& rows, const fs::path& csv_path) {
    std::ifstream csv(csv_path);
    if (!csv) {
        std::fprintf(stderr, "fbspeed: %s: cannot read\n", csv_path.c_str());
        return 2;
    }
    std::map<std::string, std::vector<double>> recorded;
    std::string line;
    std::getline(csv, line);  // the header
    while (std::getline(csv, line)) {
        std::vector<std::string> f;
        std::stringstream fields(line);
        for (std::string v; std::getline(fields, v, ',');)
            f.push_back(v);
        if (f.size() != 12) continue;
        std::vector<double> values;
        for (std::size_t i = 6; i < 12; ++i)
            values.push_back(std::strtod(f[i].c_str(), nullptr));
        recorded[f[0] + "," + f[1] + "," + f[2] + "," + f[3] + "," + f[4]] = values;
    }
    int bad = 0;
    const char* names[6] = {"spp", "rgba_rmse", "z_rel", "n_deg", "label_rate", "coverage"};
    for (const Row& r : rows) {
        const std::string key = r.scene + "," + r.filter + "," + r.family + "," +
                                std::to_string(r.min) + "," + std::to_string(r.max);
        const auto it = recorded.find(key);
        if (it == recorded.end()) {
            std::printf("%s: not in %s\n", key.c_str(), csv_path.c_str());
            ++bad;
            continue;
        }
        const double now[6] = {r.spp,     r.e.rgba_rmse,  r.e.z_rel,
                               r.e.n_deg, r.e.label_rate, r.e.coverage};
        for (int i = 0; i < 6; ++i) {
            const double want = it->second[i];
            const bool same = std::fabs(now[i] - want) <= 2e-5 * std::fabs(want) + 1e-12;
            std::printf("%s %-10s recorded %-12.6g now %-12.6g %s\n", key.c_str(), names[i], want,
                        now[i], same ? "ok" : "DIFFERENT");
            bad += !same;
        }
    }
    std::printf("fbspeed --check: %zu settings, %d figures differ from %s\n", rows.size(), bad,
                csv_path.c_str());
    return bad ? 1 : 0;
}

struct Bench {
    const char* name;
    std::size_t triangles;
};

// What a run measures: the benchmark scenes, the filters, the fixed and adaptive sample
// settings, and where it writes.
struct SpeedPlan {
    fs::path dir = fs::temp_directory_path() / "fbtrace-speed";
    fs::path out = "speed-vs-error";
    fs::path check;  // --check: the CSV of a full run to compare with
    bool quick = false;
    int repeats = 2;
    std::vector<Bench> benches;
    std::vector<std::string> filters;
    std::vector<std::pair<int, int>> fixed, adaptive;
};

// The reference must lie above every setting measured (quick: up to samples 2 2).
constexpr int kReferenceLevel = 4;

// The command line into a plan's options; false on a bad argument.
bool parse_args(int argc, char** argv, SpeedPlan& plan) {
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--dir" && i + 1 < argc)
            plan.dir = argv[++i];
        else if (a == "--out" && i + 1 < argc)
            plan.out = argv[++i];
        else if (a == "--quick")
            plan.quick = true, plan.repeats = 1;
        else if (a == "--check" && i + 1 < argc)
            plan.check = argv[++i], plan.quick = true, plan.repeats = 1;
        else
            return false;
    }
    return true;
}

// The scenes, filters and settings of a full, quick or check run.
void choose_settings(SpeedPlan& plan) {
    plan.benches = {{"100k", 100000}};
    if (!plan.quick) plan.benches.push_back({"1M", 1000000});
    plan.filters = plan.quick ? std::vector<std::string>{"box 1 1", "gauss 3 3"}
                              : std::vector<std::string>{"box 1 1", "triangle 2 2", "gauss 3 3",
                                                         "mitchell 4 4", "lanczos 4 4"};
    for (int k = -2; k <= 3; ++k)
        plan.fixed.push_back({k, k});
    for (int k = 0; k <= 3; ++k)
        plan.adaptive.push_back({k - 2, k});
    if (plan.quick) plan.fixed.pop_back(), plan.adaptive.pop_back();
    if (!plan.check.empty()) {
        // A sample of the full run: fixed 1 and 4 spp and the cheapest adaptive setting.
        plan.filters.resize(1);
        plan.fixed = {{0, 0}, {1, 1}};
        plan.adaptive = {{-2, 0}};
    }
}

// Every setting of one scene and filter against its reference; false when a render failed.
bool measure_filter(const SpeedPlan& plan, const Bench& b, const fs::path& mesh,
                    const std::string& filter, std::vector<Row>& rows) {
    const fs::path scene = plan.dir / ("speed" + std::string(b.name) + ".mi");
    std::ofstream(scene) << scene_text(mesh.filename().string(), filter);
    fbtrace::render::SessionReport reference;
    std::fprintf(stderr, "fbspeed: %s, filter %s: reference (samples %d %d)\n", b.name,
                 filter.c_str(), kReferenceLevel, kReferenceLevel);
    if (!render(scene, kReferenceLevel, kReferenceLevel, 1, reference)) return false;
    for (const auto& [family, settings] :
         {std::pair{"fixed", plan.fixed}, std::pair{"adaptive", plan.adaptive}}) {
        for (const auto& [lo, hi] : settings) {
            fbtrace::render::SessionReport report;
            if (!render(scene, lo, hi, plan.repeats, report)) return false;
            const auto& f = report.frames[0];
            Row row{b.name,
                    filter.substr(0, filter.find(' ')),
                    family,
                    lo,
                    hi,
                    f.stats.seconds,
                    double(f.stats.final_samples) / (double(f.width) * f.height),
                    {}};
            row.e = compare(f.buffers, reference.frames[0].buffers);
            rows.push_back(row);
            std::fprintf(stderr, "  samples %2d %2d  %.3f s  rgba rmse %.5f\n", lo, hi, row.seconds,
                         row.e.rgba_rmse);
        }
    }
    return true;
}

// Every scene of the plan (its mesh written first when missing); false after a failure.
bool measure(const SpeedPlan& plan, std::vector<Row>& rows) {
    for (const Bench& b : plan.benches) {
        const fs::path mesh = plan.dir / ("blob" + std::string(b.name) + ".obj");
        std::size_t written = 0;
        std::string error;
        if (!fs::exists(mesh) &&
            !fbtrace::tools::write_blob_obj(mesh, b.triangles, written, error)) {
            std::fprintf(stderr, "fbspeed: %s\n", error.c_str());
            return false;
        }
        for (const std::string& filter : plan.filters)
            if (!measure_filter(plan, b, mesh, filter, rows)) return false;
    }
    return true;
}

void write_csv(const fs::path& out, const std::vector<Row>& rows) {
    std::ofstream csv(out.string() + ".csv");
    csv << "scene,filter,family,min,max,seconds,spp,rgba_rmse,z_rel,n_deg,label_rate,"
           "coverage\n";
    for (const Row& r : rows)
        csv << r.scene << ',' << r.filter << ',' << r.family << ',' << r.min << ',' << r.max << ','
            << r.seconds << ',' << r.spp << ',' << r.e.rgba_rmse << ',' << r.e.z_rel << ','
            << r.e.n_deg << ',' << r.e.label_rate << ',' << r.e.coverage << '\n';
}

// The gnuplot script: one curve per scene, filter and family.
void write_gnuplot(const SpeedPlan& plan) {
    const fs::path& out = plan.out;
    std::ofstream gp(out.string() + ".gnuplot");
    gp << "set terminal pngcairo size 1100,520 font ',10'\nset output '" << out.filename().string()
       << ".png'\nset datafile separator ','\nset logscale xy\nset grid\n"
          "set xlabel 'render time (s)'\nset ylabel 'rgba RMSE against samples "
       << kReferenceLevel << " " << kReferenceLevel
       << "'\nset key outside right\nset multiplot layout 1," << plan.benches.size() << "\n";
    for (const Bench& b : plan.benches) {
        gp << "set title 'bench " << b.name << " (640x480, lit, every buffer)'\nplot ";
        bool first = true;
        for (const std::string& filter : plan.filters)
            for (const char* family : {"fixed", "adaptive"}) {
                const std::string f = filter.substr(0, filter.find(' '));
                gp << (first ? "" : ", \\\n     ") << "'" << out.filename().string()
                   << ".csv' using ((strcol(1) eq '" << b.name << "' && strcol(2) eq '" << f
                   << "' && strcol(3) eq '" << family << "') ? $6 : NaN):8 with linespoints "
                   << (std::string(family) == "fixed" ? "dt 1" : "dt 2") << " title '" << f << " "
                   << family << "'";
                first = false;
            }
        gp << "\n";
    }
    gp << "unset multiplot\n";
}

// The report's table: one line per measured setting.
void report_table(const std::vector<Row>& rows, std::ostringstream& md) {
    md << "| scene | filter | family | samples | spp | time s | rgba RMSE | z rel. err | n err ° | "
          "label mismatch | coverage err |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
    char line[512];
    for (const Row& r : rows) {
        std::snprintf(line, sizeof line,
                      "| %s | %s | %s | %d %d | %.3g | %.4f | %.5f | %.2e | %.3f | %.4f | %.5f |\n",
                      r.scene.c_str(), r.filter.c_str(), r.family.c_str(), r.min, r.max, r.spp,
                      r.seconds, r.e.rgba_rmse, r.e.z_rel, r.e.n_deg, r.e.label_rate, r.e.coverage);
        md << line;
    }
}

// The fixed settings of levels 0 and up with a measured rgba error, of one scene and filter.
std::vector<const Row*> fixed_rows(const std::vector<Row>& rows, const char* scene,
                                   const std::string& filter) {
    std::vector<const Row*> out;
    for (const Row& r : rows)
        if (r.scene == scene && r.filter == filter && r.family == std::string("fixed") &&
            r.min >= 0 && r.e.rgba_rmse > 0)
            out.push_back(&r);
    return out;
}

// The convergence slopes per scene and filter, then the range of the rgba slopes.
void report_slopes(const SpeedPlan& plan, const std::vector<Row>& rows, std::ostringstream& md) {
    md << "\n### Convergence slopes (fixed settings, levels 0–3: error against samples per "
          "pixel)\n\n"
          "| scene | filter | rgba RMSE | coverage err | label mismatch | against time (rgba) |\n"
          "|---|---|---|---|---|---|\n";
    char line[512];
    double lo = 0, hi = 0;
    bool any = false;
    for (const Bench& b : plan.benches)
        for (const std::string& filter : plan.filters) {
            const std::string f = filter.substr(0, filter.find(' '));
            std::vector<double> spp, t, rgba, cov, lab;
            for (const Row* r : fixed_rows(rows, b.name, f)) {
                spp.push_back(r->spp), t.push_back(r->seconds), rgba.push_back(r->e.rgba_rmse);
                cov.push_back(r->e.coverage), lab.push_back(r->e.label_rate);
            }
            std::snprintf(line, sizeof line, "| %s | %s | %.2f | %.2f | %.2f | %.2f |\n", b.name,
                          f.c_str(), slope(spp, rgba), slope(spp, cov), slope(spp, lab),
                          slope(t, rgba));
            md << line;
            if (spp.size() < 2) continue;
            const double s = slope(spp, rgba);
            lo = any ? std::min(lo, s) : s, hi = any ? std::max(hi, s) : s, any = true;
        }
    std::snprintf(line, sizeof line,
                  "\nMeasured rgba slopes: %.2f to %.2f. Theory: -0.5 for independent random "
                  "samples, -0.75 for jittered (stratified) samples on edges, -1 or steeper "
                  "where the pixel is smooth; an image mixes both, so a measured slope "
                  "between -0.5 and -1 means the stratification pays.\n",
                  lo, hi);
    md << line;
}

// The best setting per time budget. Budgets run from the fastest setting of each scene up,
// in steps of about 3x (two significant digits), so that every row has a candidate whatever
// the machine's speed.
void report_budgets(const SpeedPlan& plan, const std::vector<Row>& rows, std::ostringstream& md) {
    md << "\n### Best setting per time budget (lowest rgba RMSE within the budget)\n\n"
          "| scene | budget s | best setting | time s | rgba RMSE |\n|---|---|---|---|---|\n";
    char line[512];
    for (const Bench& b : plan.benches) {
        double fastest = 0;
        for (const Row& r : rows)
            if (r.scene == b.name && (fastest == 0 || r.seconds < fastest)) fastest = r.seconds;
        std::vector<double> budgets;
        for (double m : {1.0, 3.0, 10.0, 30.0, 100.0, 300.0}) {
            const double v = fastest * m * 1.05;
            const double p = std::pow(10.0, std::floor(std::log10(v)) - 1);
            budgets.push_back(std::ceil(v / p) * p);
        }
        for (double budget : budgets) {
            const Row* best = nullptr;
            for (const Row& r : rows)
                if (r.scene == b.name && r.seconds <= budget &&
                    (!best || r.e.rgba_rmse < best->e.rgba_rmse))
                    best = &r;
            if (!best) continue;
            std::snprintf(line, sizeof line,
                          "| %s | %.3g | %s, %s, samples %d %d | %.3f | %.4f |\n", b.name, budget,
                          best->filter.c_str(), best->family.c_str(), best->min, best->max,
                          best->seconds, best->e.rgba_rmse);
            md << line;
        }
    }
}

}  // namespace

int main(int argc, char** argv) {
    SpeedPlan plan;
    if (!parse_args(argc, argv, plan)) {
        std::fprintf(stderr,
                     "usage: fbspeed [--dir DIR] [--out PREFIX] [--quick | --check CSV]\n"
                     "  writes PREFIX.md (report), PREFIX.csv and PREFIX.gnuplot;\n"
                     "  --check: re-renders a few settings of the 100k scene and compares\n"
                     "  their error figures with CSV (a full run's), exit 1 if any differ\n");
        return 2;
    }
    fs::create_directories(plan.dir);
    choose_settings(plan);
    std::vector<Row> rows;
    if (!measure(plan, rows)) return 1;
    if (!plan.check.empty()) return check_rows(rows, plan.check);
    write_csv(plan.out, rows);
    write_gnuplot(plan);
    std::ostringstream md;
    report_table(rows, md);
    report_slopes(plan, rows, md);
    report_budgets(plan, rows, md);
    std::ofstream(plan.out.string() + ".md") << md.str();
    std::printf("%s", md.str().c_str());
    return 0;
}
