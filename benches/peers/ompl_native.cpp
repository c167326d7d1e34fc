// Native OMPL on the peers suite (issue 18): PRM, PRM*, LazyPRM*, RRTConnect and BIT* with a C++
// validity checker of twolink's exact geometry, each followed by simplifySolution().
//
// Built by benches/peers/run.sh (g++, Debian's libompl-dev 1.5); compare.py writes each scene's
// validated geometry (Scene.collision_geometry() of the twolink wheel) in the plain-text form
// read below, runs this program, and checks every returned path densely against twolink's own
// exact check. Usage:
//
//     ompl_native SCENE.txt OUT.json TIME_LIMIT_S SEED NODES NEIGHBORS MOTION_STEP_RAD
//     ompl_native --check SCENE.txt CONFIGS.txt OUT.txt   (the checker alone, see check_mode)
//
// The geometry (the same closed sets as twolink's `Checker`, crates/cspace/src/collision.rs):
// - each link a brick in its own frame, x in [x_min, x_max], |y| <= half_width (or a capsule:
//   the segment from x_min to x_max grown by half_width), link 1 rotated by q1 about the base,
//   link 2 by q1 + q2 about the elbow a1 (cos q1, sin q1);
// - obstacles: disks, convex polygons (rectangles, the convex pieces of a polygon), joint boxes;
// - a configuration is invalid when a link is within `margin` of a workspace obstacle (touching
//   counts), when it lies in a closed joint box, or beyond the joint limits.
//
// Input lines: `margin M`, `limits LO1 HI1 LO2 HI2`, `a1 A`, `link K brick|capsule XMIN XMAX HW`,
// `circle CX CY R`, `piece N X1 Y1 ... XN YN` (counter-clockwise), `box Q1MIN Q2MIN Q1MAX Q2MAX`,
// `query S1 S2 G1 G2`. Output: one JSON object (builds, and per query and planner the status,
// CPU times in ms and wall times, checker calls, raw and simplified waypoints).

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/LazyPRMstar.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <stdexcept>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace ob = ompl::base;
namespace og = ompl::geometric;

struct V {
    double x, y;
};
static V sub(V a, V b) { return {a.x - b.x, a.y - b.y}; }
static double dot(V a, V b) { return a.x * b.x + a.y * b.y; }
static double cross(V a, V b) { return a.x * b.y - a.y * b.x; }

// Distance from p to the segment a-b.
static double point_segment(V p, V a, V b) {
    V ab = sub(b, a), ap = sub(p, a);
    double l2 = dot(ab, ab);
    double t = l2 > 0 ? std::clamp(dot(ap, ab) / l2, 0.0, 1.0) : 0.0;
    V d = {ap.x - t * ab.x, ap.y - t * ab.y};
    return std::hypot(d.x, d.y);
}

// True when the closed convex polygons (counter-clockwise) intersect: no separating edge normal.
static bool convex_overlap(const std::vector<V>& a, const std::vector<V>& b) {
    auto separated = [](const std::vector<V>& p, const std::vector<V>& q) {
        for (size_t i = 0; i < p.size(); ++i) {
            V e = sub(p[(i + 1) % p.size()], p[i]);
            bool all_out = true;
            for (const V& v : q)
                if (cross(e, sub(v, p[i])) >= 0) {  // on or left of the edge: inside its half plane
                    all_out = false;
                    break;
                }
            if (all_out) return true;
        }
        return false;
    };
    return !separated(a, b) && !separated(b, a);
}

// Distance between closed convex polygons (0 when they meet).
static double convex_distance(const std::vector<V>& a, const std::vector<V>& b) {
    if (convex_overlap(a, b)) return 0.0;
    double d = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < a.size(); ++i)
        for (const V& v : b) d = std::min(d, point_segment(v, a[i], a[(i + 1) % a.size()]));
    for (size_t i = 0; i < b.size(); ++i)
        for (const V& v : a) d = std::min(d, point_segment(v, b[i], b[(i + 1) % b.size()]));
    return d;
}

// Distance between the segment p-q and a closed convex polygon (0 when they meet).
static double segment_polygon(V p, V q, const std::vector<V>& poly) {
    auto inside = [&](V v) {
        for (size_t i = 0; i < poly.size(); ++i)
            if (cross(sub(poly[(i + 1) % poly.size()], poly[i]), sub(v, poly[i])) < 0) return false;
        return true;
    };
    if (inside(p) || inside(q)) return 0.0;
    double d = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < poly.size(); ++i) {
        V a = poly[i], b = poly[(i + 1) % poly.size()];
        // proper or touching crossing of p-q and a-b
        double d1 = cross(sub(q, p), sub(a, p)), d2 = cross(sub(q, p), sub(b, p));
        double d3 = cross(sub(b, a), sub(p, a)), d4 = cross(sub(b, a), sub(q, a));
        if (((d1 <= 0 && d2 >= 0) || (d1 >= 0 && d2 <= 0)) && ((d3 <= 0 && d4 >= 0) || (d3 >= 0 && d4 <= 0)))
            return 0.0;
        d = std::min({d, point_segment(a, p, q), point_segment(p, a, b), point_segment(q, a, b)});
    }
    return d;
}

struct Link {
    bool capsule = false;
    double x_min = 0, x_max = 0, hw = 0;
    double reach() const { return capsule ? std::max(std::abs(x_min), std::abs(x_max)) + hw
                                          : std::hypot(std::max(std::abs(x_min), std::abs(x_max)), hw); }
};

struct Obstacle {
    bool circle = false;
    V c{0, 0};
    double r = 0;          // circle radius, or the bounding radius of a polygon about c
    std::vector<V> poly;   // a convex piece, counter-clockwise
};

struct Box {
    double lo1, lo2, hi1, hi2;
};

struct Scene {
    double margin = 0, a1 = 0;
    double lo[2] = {0, 0}, hi[2] = {0, 0};
    Link links[2];
    std::vector<Obstacle> obstacles;
    std::vector<Box> boxes;
    std::vector<std::array<double, 4>> queries;
};

struct Checker {
    const Scene& s;
    // PRM checks for a solution in a second thread: the count is atomic
    mutable std::atomic<unsigned long> calls{0};

    // Distance of link k (posed at origin o, angle th) from obstacle ob, or +inf if the bounding
    // circles show it is farther than the margin.
    double link_distance(const Link& l, V o, double th, const Obstacle& obs) const {
        double c = std::cos(th), sn = std::sin(th);
        V rel = sub(obs.c, o);
        if (std::hypot(rel.x, rel.y) - obs.r - l.reach() > s.margin) return std::numeric_limits<double>::infinity();
        auto to_link = [&](V w) {
            V d = sub(w, o);
            return V{c * d.x + sn * d.y, -sn * d.x + c * d.y};
        };
        if (obs.circle) {
            V p = to_link(obs.c);
            if (l.capsule) return std::max(0.0, point_segment(p, {l.x_min, 0}, {l.x_max, 0}) - l.hw - obs.r);
            double dx = std::max({l.x_min - p.x, 0.0, p.x - l.x_max});
            double dy = std::max(std::abs(p.y) - l.hw, 0.0);
            return std::max(0.0, std::hypot(dx, dy) - obs.r);
        }
        std::vector<V> q;
        q.reserve(obs.poly.size());
        for (const V& w : obs.poly) q.push_back(to_link(w));
        if (l.capsule) return std::max(0.0, segment_polygon({l.x_min, 0}, {l.x_max, 0}, q) - l.hw);
        std::vector<V> rect = {{l.x_min, -l.hw}, {l.x_max, -l.hw}, {l.x_max, l.hw}, {l.x_min, l.hw}};
        return convex_distance(rect, q);
    }

    bool valid(double q1, double q2) const {
        calls.fetch_add(1, std::memory_order_relaxed);
        if (!(q1 >= s.lo[0] && q1 <= s.hi[0] && q2 >= s.lo[1] && q2 <= s.hi[1])) return false;
        for (const Box& b : s.boxes)
            if (q1 >= b.lo1 && q1 <= b.hi1 && q2 >= b.lo2 && q2 <= b.hi2) return false;
        V elbow = {s.a1 * std::cos(q1), s.a1 * std::sin(q1)};
        for (const Obstacle& o : s.obstacles) {
            if (link_distance(s.links[0], {0, 0}, q1, o) <= s.margin) return false;
            if (link_distance(s.links[1], elbow, q1 + q2, o) <= s.margin) return false;
        }
        return true;
    }
};

static Scene read_scene(const char* path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error(std::string("cannot read ") + path);
    Scene s;
    std::string line;
    while (std::getline(in, line)) {
        std::istringstream ls(line);
        std::string key;
        if (!(ls >> key) || key[0] == '#') continue;
        if (key == "margin") ls >> s.margin;
        else if (key == "a1") ls >> s.a1;
        else if (key == "limits") ls >> s.lo[0] >> s.hi[0] >> s.lo[1] >> s.hi[1];
        else if (key == "link") {
            int k;
            std::string shape;
            ls >> k >> shape;
            Link& l = s.links[k];
            l.capsule = shape == "capsule";
            ls >> l.x_min >> l.x_max >> l.hw;
        } else if (key == "circle") {
            Obstacle o;
            o.circle = true;
            ls >> o.c.x >> o.c.y >> o.r;
            s.obstacles.push_back(o);
        } else if (key == "piece") {
            Obstacle o;
            int n;
            ls >> n;
            for (int i = 0; i < n; ++i) {
                V v;
                ls >> v.x >> v.y;
                o.poly.push_back(v);
                o.c.x += v.x / n;
                o.c.y += v.y / n;
            }
            for (const V& v : o.poly) o.r = std::max(o.r, std::hypot(v.x - o.c.x, v.y - o.c.y));
            s.obstacles.push_back(o);
        } else if (key == "box") {
            Box b;
            ls >> b.lo1 >> b.lo2 >> b.hi1 >> b.hi2;
            s.boxes.push_back(b);
        } else if (key == "query") {
            std::array<double, 4> q;
            ls >> q[0] >> q[1] >> q[2] >> q[3];
            s.queries.push_back(q);
        } else
            throw std::runtime_error("unknown line: " + line);
        if (ls.fail()) throw std::runtime_error("bad line: " + line);
    }
    return s;
}

// Times are CPU time of the process (all its threads: PRM checks for a solution in a second one),
// so that the load of a shared machine does not count; the wall time is recorded beside it.
struct Clock {
    double cpu_ms, wall_ms;
    static Clock now() {
        timespec t;
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
        double wall = std::chrono::duration<double, std::milli>(
                          std::chrono::steady_clock::now().time_since_epoch()).count();
        return {t.tv_sec * 1e3 + t.tv_nsec * 1e-6, wall};
    }
};
static double ms_since(const Clock& t0) { return Clock::now().cpu_ms - t0.cpu_ms; }
static double wall_since(const Clock& t0) { return Clock::now().wall_ms - t0.wall_ms; }

struct Setup {
    std::shared_ptr<ob::RealVectorStateSpace> space;
    std::shared_ptr<og::SimpleSetup> ss;
};

static Setup make_setup(const Scene& s, const Checker& chk, double motion_step) {
    Setup o;
    o.space = std::make_shared<ob::RealVectorStateSpace>(2);
    ob::RealVectorBounds b(2);
    for (int d = 0; d < 2; ++d) {
        b.setLow(d, s.lo[d]);
        b.setHigh(d, s.hi[d]);
    }
    o.space->setBounds(b);
    o.ss = std::make_shared<og::SimpleSetup>(o.space);
    o.ss->setStateValidityChecker([&chk](const ob::State* st) {
        const auto* v = st->as<ob::RealVectorStateSpace::StateType>();
        return chk.valid(v->values[0], v->values[1]);
    });
    auto si = o.ss->getSpaceInformation();
    si->setStateValidityCheckingResolution(motion_step / o.space->getMaximumExtent());
    // any solution satisfies the objective: the asymptotically optimal planners stop at their
    // first solution (otherwise they run to the time limit), then simplifySolution() as for all
    auto obj = std::make_shared<ob::PathLengthOptimizationObjective>(si);
    obj->setCostThreshold(ob::Cost(std::numeric_limits<double>::infinity()));
    o.ss->setOptimizationObjective(obj);
    return o;
}

static void set_query(Setup& o, const std::array<double, 4>& q) {
    ob::ScopedState<> a(o.space), g(o.space);
    a[0] = q[0];
    a[1] = q[1];
    g[0] = q[2];
    g[1] = q[3];
    o.ss->getProblemDefinition()->clearSolutionPaths();
    o.ss->setStartAndGoalStates(a, g);
}

static void path_json(std::ostream& out, const og::PathGeometric& p) {
    out << "[";
    char buf[64];
    for (size_t i = 0; i < p.getStateCount(); ++i) {
        const auto* v = p.getState(i)->as<ob::RealVectorStateSpace::StateType>();
        std::snprintf(buf, sizeof buf, "%s[%.17g,%.17g]", i ? "," : "", v->values[0], v->values[1]);
        out << buf;
    }
    out << "]";
}

// One query: solve (until an exact solution or the time limit), simplifySolution(); JSON record.
static void solve_json(std::ostream& out, Setup& o, const Checker& chk, double time_limit) {
    unsigned long c0 = chk.calls;
    auto pdef = o.ss->getProblemDefinition();
    auto t0 = Clock::now();
    ob::PlannerStatus st = o.ss->solve(ob::plannerOrTerminationCondition(
        ob::timedPlannerTerminationCondition(time_limit), ob::exactSolnPlannerTerminationCondition(pdef)));
    double solve_ms = ms_since(t0);
    double wall_ms = wall_since(t0);
    bool found = o.ss->haveExactSolutionPath();
    std::ostringstream raw;
    auto t1 = Clock::now();
    if (found) {
        path_json(raw, o.ss->getSolutionPath());
        o.ss->simplifySolution();
    }
    double simplify_ms = ms_since(t1);
    wall_ms += wall_since(t1);
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "{\"status\":\"%s\",\"found\":%s,\"solve_ms\":%.6f,\"simplify_ms\":%.6f,\"query_ms\":%.6f,"
                  "\"wall_ms\":%.6f,\"checker_calls\":%lu",
                  st.asString().c_str(), found ? "true" : "false", solve_ms, found ? simplify_ms : 0.0,
                  solve_ms + (found ? simplify_ms : 0.0), wall_ms, chk.calls.load() - c0);
    out << buf;
    if (found) {
        out << ",\"raw_path\":" << raw.str() << ",\"path\":";
        path_json(out, o.ss->getSolutionPath());
    }
    out << "}";
}

// `ompl_native --check SCENE.txt CONFIGS.txt OUT.txt`: the checker's answer (1 valid, 0 not) for
// each line `q1 q2` of CONFIGS.txt, one per line, to compare with twolink's exact check.
static int check_mode(const char* scene, const char* configs, const char* outp) {
    Scene s = read_scene(scene);
    Checker chk{s};
    std::ifstream in(configs);
    std::ofstream out(outp);
    double q1, q2;
    while (in >> q1 >> q2) out << (chk.valid(q1, q2) ? 1 : 0) << "\n";
    out.close();
    return out ? 0 : 1;
}

int main(int argc, char** argv) {
    if (argc == 5 && std::string(argv[1]) == "--check") {
        try {
            return check_mode(argv[2], argv[3], argv[4]);
        } catch (const std::exception& e) {
            std::cerr << "ompl_native: " << e.what() << "\n";
            return 1;
        }
    }
    if (argc != 8) {
        std::cerr << "usage: ompl_native SCENE.txt OUT.json TIME_LIMIT_S SEED NODES NEIGHBORS MOTION_STEP_RAD\n";
        return 2;
    }
    try {
        Scene s = read_scene(argv[1]);
        double time_limit = std::stod(argv[3]);
        unsigned seed = static_cast<unsigned>(std::stoul(argv[4]));
        unsigned nodes = static_cast<unsigned>(std::stoul(argv[5]));
        unsigned neighbors = static_cast<unsigned>(std::stoul(argv[6]));
        double step = std::stod(argv[7]);
        // OMPL's seed seeds the generator of every new RNG instance; it is set again before each
        // planner (OMPL logs that as an error, hence no log), so each run is independent of the
        // ones before it
        ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
        Checker chk{s};
        std::ofstream out(argv[2]);
        // from the version numbers: Debian's config.h leaves the OMPL_VERSION string empty
        out << "{\"ompl_version\":\"" << OMPL_MAJOR_VERSION << '.' << OMPL_MINOR_VERSION << '.'
            << OMPL_PATCH_VERSION << "\",\"queries\":" << s.queries.size();

        // PRM: one roadmap of `nodes` milestones per scene, reused by every query, as twolink's
        out << ",\"PRM\":{";
        if (!s.queries.empty()) {
            ompl::RNG::setSeed(seed);
            Setup o = make_setup(s, chk, step);
            auto prm = std::make_shared<og::PRM>(o.ss->getSpaceInformation());
            prm->setMaxNearestNeighbors(neighbors);
            o.ss->setPlanner(prm);
            set_query(o, s.queries[0]);
            o.ss->setup();
            unsigned long c0 = chk.calls;
            auto t0 = Clock::now();
            prm->growRoadmap(ob::PlannerTerminationCondition([&] { return prm->milestoneCount() >= nodes; }));
            double build_ms = ms_since(t0);
            double build_wall_ms = wall_since(t0);
            char buf[240];
            std::snprintf(buf, sizeof buf,
                          "\"build_ms\":%.6f,\"build_wall_ms\":%.6f,\"milestones\":%u,\"edges\":%u,\"checker_calls\":%lu",
                          build_ms, build_wall_ms, prm->milestoneCount(), prm->edgeCount(), chk.calls.load() - c0);
            out << buf << ",\"runs\":[";
            for (size_t k = 0; k < s.queries.size(); ++k) {
                prm->clearQuery();
                set_query(o, s.queries[k]);
                out << (k ? "," : "");
                solve_json(out, o, chk, time_limit);
            }
            out << "]";
        }
        out << "}";

        const char* names[] = {"PRMstar", "LazyPRMstar", "RRTConnect", "BITstar"};
        for (const char* name : names) {
            out << ",\"" << name << "\":{\"runs\":[";
            for (size_t k = 0; k < s.queries.size(); ++k) {
                // a fresh planner from a re-seeded generator for every query
                ompl::RNG::setSeed(seed);
                Setup o = make_setup(s, chk, step);
                auto si = o.ss->getSpaceInformation();
                std::string n = name;
                ob::PlannerPtr p;
                if (n == "PRMstar") p = std::make_shared<og::PRMstar>(si);
                else if (n == "LazyPRMstar") p = std::make_shared<og::LazyPRMstar>(si);
                else if (n == "RRTConnect") p = std::make_shared<og::RRTConnect>(si);
                else p = std::make_shared<og::BITstar>(si);
                o.ss->setPlanner(p);
                set_query(o, s.queries[k]);
                out << (k ? "," : "");
                solve_json(out, o, chk, time_limit);
            }
            out << "]}";
        }
        out << "}\n";
        out.close();
        if (!out) throw std::runtime_error(std::string("cannot write ") + argv[2]);
    } catch (const std::exception& e) {
        std::cerr << "ompl_native: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
