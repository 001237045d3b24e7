// stability: the torture suite at full size. For each place where the textbook method fails
// (tests/renderer/naive/naive_methods.h), the naive method and Tessera's measured on the very
// same rays or scenes over a range of scales; prints the table (failure mode, parameter
// range, naive failures, Tessera failures) and writes every measured point as CSV, and the
// chart of failure rate against scale per mode (PNG, drawn by plot_stability.py).
//
//   stability [--quick] [--csv FILE] [--chart FILE.png]
//
// --quick runs each mode small and on few scales (CTest runs it, to prove it runs); the
// measurements are those of tests/renderer/trace/stability_test.cpp (stability_measures.h), which
// assert Tessera's side. The chart needs python3 with matplotlib; without it the CSV is still
// written and the table printed; $PYTHON picks the interpreter (default python3).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "stability_measures.h"
#include "tessera/scene_json.h"

namespace {

using namespace tessera;
using namespace tessera::testing;

struct Options {
    bool quick = false;
    std::string csv = "stability.csv";
    std::string chart;  // empty: no chart
};

[[noreturn]] void usage(const char* why) {
    std::fprintf(
        stderr, "stability: %s\nusage: stability [--quick] [--csv FILE] [--chart FILE.png]\n", why);
    std::exit(2);
}

Options parse(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) usage(("missing value after " + a).c_str());
            return argv[++i];
        };
        if (a == "--quick") {
            o.quick = true;
        } else if (a == "--csv") {
            o.csv = value();
        } else if (a == "--chart") {
            o.chart = value();
        } else {
            usage(("unknown argument " + a).c_str());
        }
    }
    return o;
}

// One measured point: `failures` out of `trials` for one method of one mode at one value of
// the mode's parameter.
struct Point {
    std::string mode;       // the failure mode, as the table and chart name it
    std::string parameter;  // what the x axis measures
    std::string method;     // "Tessera" or the naive method
    double x = 0;
    Count count;
};

// The rows of one mode, in the order measured.
class Results {
  public:
    void add(const std::string& mode, const std::string& parameter, const std::string& method,
             double x, const Count& c) {
        points_.push_back({mode, parameter, method, x, c});
    }
    const std::vector<Point>& points() const { return points_; }

  private:
    std::vector<Point> points_;
};

std::vector<double> decades(double from, double to, double step = 10) {
    std::vector<double> v;
    for (double x = from; x <= to * 1.0001; x *= step)
        v.push_back(x);
    return v;
}

Scene whitted(int width, int height) {
    std::ifstream in(TESSERA_SCENES_DIR "/whitted.json");
    std::stringstream text;
    text << in.rdbuf();
    Scene s = parse_scene(text.str()).value();
    s.image = {width, height};
    return s;
}

// ---- the six modes ------------------------------------------------------------------------

void far_spheres(Results& r, bool quick) {
    const std::string mode = "1. sphere, far and small", x = "distance / radius";
    for (double d : decades(10, 1e9, quick ? 1e4 : 10)) {
        const FarSphere f = far_sphere(d, quick ? 24 : 256);
        Count naive = f.naive_pixels, ours = f.tessera_pixels;
        naive += f.naive_grazing;
        ours += f.tessera_grazing;
        r.add(mode, x, "textbook quadratic", d, naive);
        r.add(mode, x, "Tessera", d, ours);
        std::printf(
            "  %-28s distance %8.0e: hit/miss wrong %6llu vs %llu of %llu; worst "
            "relative error of t %.2e vs %.2e\n",
            mode.c_str(), d, static_cast<unsigned long long>(naive.failures),
            static_cast<unsigned long long>(ours.failures),
            static_cast<unsigned long long>(ours.trials), f.naive_t_error, f.tessera_t_error);
    }
    for (double d : decades(10, 1e9, quick ? 1e4 : 100)) {
        const FarMesh f = far_mesh(d, quick ? 1 : 3, quick ? 16 : 96);
        r.add("1b. mesh, far and small", x, "Moller-Trumbore (double)", d, f.naive_pixels);
        r.add("1b. mesh, far and small", x, "Tessera", d, f.tessera_pixels);
    }
}

void offsets(Results& r, bool quick) {
    const std::vector<double> epsilons{1e-2, 1e-4, 1e-6, 1e-9};
    const ScaleReference ref = scale_reference(quick ? whitted(48, 36) : whitted(160, 120), 2);
    const std::vector<double> translations =
        quick ? std::vector<double>{0, 1e4} : std::vector<double>{0, 1e2, 1e4};
    Count nonfinite;
    for (double translation : translations) {
        char mode[96];
        std::snprintf(mode, sizeof mode, "2. self-intersection, moved %g sizes", translation);
        for (double scale : decades(1e-4, 1e5, quick ? 1e3 : 10)) {
            const ScaleCase c = scale_case(ref, scale, translation, epsilons, 2);
            r.add(mode, "scale", "Tessera", scale, c.tessera);
            for (std::size_t i = 0; i < epsilons.size(); ++i) {
                char name[48];
                std::snprintf(name, sizeof name, "fixed epsilon %g", epsilons[i]);
                r.add(mode, "scale", name, scale, c.naive[i]);
            }
            nonfinite += c.tessera_nonfinite;
        }
    }
    r.add("5c. NaN/Inf pixels, Whitted scene at every scale", "the renders of mode 2", "Tessera", 1,
          nonfinite);
}

void watertight(Results& r, bool quick) {
    const std::string mode = "3. watertight mesh (rays at edges, vertices)";
    const std::vector<double> translations =
        quick ? std::vector<double>{0, 1e6} : std::vector<double>{0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6};
    for (double translation : translations) {
        const LeakCase c =
            leak_case(quick ? 3 : 5, translation, quick ? 4000 : 200000, quick ? 16 : 128, 7);
        // The chart's x axis is logarithmic: the mesh at the origin is drawn at 1.
        const double x = std::max(translation, 1.0);
        r.add(mode, "distance from the origin / radius", "Moller-Trumbore (double)", x,
              c.naive_double);
        r.add(mode, "distance from the origin / radius", "Moller-Trumbore (float)", x,
              c.naive_float);
        Count ours = c.tessera;
        ours += c.tessera_image;
        r.add(mode, "distance from the origin / radius", "Tessera", x, ours);
    }
}

void barycentric(Results& r, bool quick) {
    const std::string mode = "4. r + s + t == 1 (true hits rejected)";
    for (double scale : decades(1e-4, 1e4, quick ? 1e4 : 10)) {
        const BarycentricCase c = barycentric_case(scale, quick ? 500 : 20000, 3);
        Count ours = c.tessera_missed;
        ours += c.tessera_false;
        r.add(mode, "triangle size", "tutorial r + s + t == 1", scale, c.tutorial_missed);
        r.add(mode, "triangle size", "Tessera", scale, ours);
    }
}

void degenerate(Results& r, bool quick) {
    for (double e = -300; e <= 300; e += quick ? 150 : 25) {
        const double size = std::pow(10.0, e);
        const SizeCase c = size_case(size, quick ? 20 : 1000);
        r.add("5a. sphere radius 1e-300 .. 1e300", "radius", "textbook quadratic", size,
              c.naive_sphere);
        r.add("5a. sphere radius 1e-300 .. 1e300", "radius", "Tessera", size, c.tessera_sphere);
        if (std::fabs(e) > 150) continue;  // Tessera's triangles end at 1e150 (the normal)
        r.add("5b. triangle size 1e-150 .. 1e150", "size", "Moller-Trumbore (double)", size,
              c.naive_triangle);
        r.add("5b. triangle size 1e-150 .. 1e150", "size", "Tessera", size, c.tessera_triangle);
    }
    Count torture;
    for (const TortureScene& t : torture_scenes(quick ? 16 : 128)) {
        const Count nan = nonfinite_pixels(render_image(t.scene, 2));
        torture += nan;
        std::printf("  5. torture scene: %-62s NaN/Inf pixels %llu of %llu\n", t.name.c_str(),
                    static_cast<unsigned long long>(nan.failures),
                    static_cast<unsigned long long>(nan.trials));
    }
    r.add("5d. NaN/Inf pixels of the torture scenes",
          "grazing, parallel, on-surface, TIR, "
          "degenerate, radii 1e-300 .. 1e300",
          "Tessera", 1, torture);
    const Count poisoned = poisoned_numbers_accepted(everything_scene(whitted(32, 24)));
    r.add("5e. scene numbers set to NaN/Inf, accepted", "every number of the scene, 3 ways",
          "Tessera validation", 1, poisoned);
}

void terminator(Results& r, bool quick) {
    const std::string mode = "6. shadow terminator (lit pixels in shadow)";
    for (int levels = 0; levels <= (quick ? 1 : 5); ++levels) {
        const TerminatorCase c = terminator_case(levels, quick ? 32 : 256);
        const double triangles = static_cast<double>(c.triangles);
        r.add(mode, "triangles of the sphere", "shadow rays from the flat triangle", triangles,
              c.flat);
        r.add(mode, "triangles of the sphere", "Tessera (from the smooth surface)", triangles,
              c.smooth);
        const std::string rendered = "6. terminator as rendered (lit pixels drawn black)";
        r.add(rendered, "triangles of the sphere", "shadow rays from the flat triangle", triangles,
              rendered_terminator_artefacts(levels, quick ? 32 : 256, true));
        r.add(rendered, "triangles of the sphere", "Tessera render()", triangles,
              rendered_terminator_artefacts(levels, quick ? 32 : 256));
    }
}

// ---- the table ------------------------------------------------------------------------------

std::string range(const std::vector<const Point*>& ps) {
    double lo = ps.front()->x, hi = lo;
    for (const Point* p : ps) {
        lo = std::min(lo, p->x);
        hi = std::max(hi, p->x);
    }
    if (ps.size() == 1) return ps.front()->parameter;  // not a sweep
    char s[64];
    std::snprintf(s, sizeof s, "%g .. %g", lo, hi);
    return ps.front()->parameter + " " + s;
}

// "failures / trials (worst rate at x)" for one method of one mode.
std::string summary(const std::vector<const Point*>& ps) {
    Count total;
    const Point* worst = ps.front();
    for (const Point* p : ps) {
        total += p->count;
        if (p->count.rate() > worst->count.rate()) worst = p;
    }
    char s[128];
    if (total.failures == 0) {
        std::snprintf(s, sizeof s, "0 / %llu", static_cast<unsigned long long>(total.trials));
    } else {
        std::snprintf(s, sizeof s, "%llu / %llu (worst %.3g%% at %g)",
                      static_cast<unsigned long long>(total.failures),
                      static_cast<unsigned long long>(total.trials), 100 * worst->count.rate(),
                      worst->x);
    }
    return s;
}

void print_table(const Results& r) {
    // Per mode, in order of first appearance: the naive methods, then Tessera.
    std::vector<std::string> modes;
    std::map<std::string, std::vector<std::string>> methods;
    std::map<std::pair<std::string, std::string>, std::vector<const Point*>> by;
    for (const Point& p : r.points()) {
        if (std::find(modes.begin(), modes.end(), p.mode) == modes.end()) modes.push_back(p.mode);
        auto& m = methods[p.mode];
        if (std::find(m.begin(), m.end(), p.method) == m.end()) m.push_back(p.method);
        by[{p.mode, p.method}].push_back(&p);
    }
    std::printf(
        "\n| failure mode | parameter range | naive method | naive failures | Tessera "
        "failures |\n|---|---|---|---|---|\n");
    for (const std::string& mode : modes) {
        std::vector<std::string> naive, ours;
        for (const std::string& m : methods[mode])
            (m.rfind("Tessera", 0) == 0 ? ours : naive).push_back(m);
        const std::vector<const Point*>& first = by[{mode, (naive.empty() ? ours : naive)[0]}];
        std::string tessera;
        for (const std::string& m : ours)
            tessera += (tessera.empty() ? "" : "; ") + summary(by[{mode, m}]);
        if (naive.empty()) {
            std::printf("| %s | %s | (none) | | %s |\n", mode.c_str(), range(first).c_str(),
                        tessera.c_str());
        }
        for (std::size_t i = 0; i < naive.size(); ++i) {
            std::printf("| %s | %s | %s | %s | %s |\n", i == 0 ? mode.c_str() : "",
                        i == 0 ? range(first).c_str() : "", naive[i].c_str(),
                        summary(by[{mode, naive[i]}]).c_str(), i == 0 ? tessera.c_str() : "");
        }
    }
}

bool write_csv(const Results& r, const std::string& path) {
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (!f) return false;
    std::fprintf(f, "mode,parameter,method,x,failures,trials,rate\n");
    for (const Point& p : r.points()) {
        std::fprintf(f, "\"%s\",\"%s\",\"%s\",%.17g,%llu,%llu,%.9g\n", p.mode.c_str(),
                     p.parameter.c_str(), p.method.c_str(), p.x,
                     static_cast<unsigned long long>(p.count.failures),
                     static_cast<unsigned long long>(p.count.trials), p.count.rate());
    }
    return std::fclose(f) == 0;
}

}  // namespace

int main(int argc, char** argv) {
    const Options o = parse(argc, argv);
    Results r;
    std::printf("stability%s: the textbook methods against Tessera's\n", o.quick ? " --quick" : "");
    far_spheres(r, o.quick);
    offsets(r, o.quick);
    watertight(r, o.quick);
    barycentric(r, o.quick);
    degenerate(r, o.quick);
    terminator(r, o.quick);
    print_table(r);
    if (!write_csv(r, o.csv)) {
        std::fprintf(stderr, "stability: cannot write %s\n", o.csv.c_str());
        return 1;
    }
    std::printf("\nwrote %s\n", o.csv.c_str());
    if (!o.chart.empty()) {
        // The chart is drawn by matplotlib: a failure there loses the chart, not the table.
        // $PYTHON names the interpreter where the python3 on the PATH has no matplotlib.
        const std::string command = "\"${PYTHON:-python3}\" '" TESSERA_BENCH_DIR
                                    "/plot_stability.py' '" +
                                    o.csv + "' '" + o.chart + "'";
        if (std::system(command.c_str()) != 0) {
            std::fprintf(stderr, "stability: the chart was not drawn (python3-matplotlib?)\n");
            return 1;
        }
        std::printf("wrote %s\n", o.chart.c_str());
    }
    // Tessera's side is asserted by the tests; here any failure of it is only reported, in
    // the table. A non-zero exit is for a run that could not measure.
    return 0;
}
