// The Pinocchio side of `cargo xtask bench-peers` (its Pinocchio section): `aba` and
// `computeABADerivatives` of Pinocchio (C++, its templates instantiated here, with the
// flags of this file's build) at the states `python -m twbr_compare.pinocchio_bench` wrote.
//
//   harness MODEL.pin STATES OUT.bin RUNS
//
// MODEL.pin: `gravity gx gy gz`, one `joint NAME PARENT TYPE COORD R(9) t(3) mass lever(3)
// I(9)` line per joint in Pinocchio's order, `inputs C…` (the twbr coordinate of each
// input's joint). STATES: `count n nu`, then q (twbr's order), q̇, u per line. Writes to
// OUT.bin, per state and in twbr's coordinate order, as little-endian doubles: q̈ (n),
// ∂q̈/∂q (n×n, row-major), ∂q̈/∂q̇ (n×n), ∂q̈/∂u = M⁻¹ E (n×nu); prints one JSON line: the
// best over RUNS runs of one pass over all states, in ns per state, of each function.
// τ = E u is formed before the timed loops.

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/aba-derivatives.hpp>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

struct Problem {
  pinocchio::Model model;
  std::vector<int> vidx;   // twbr coordinate -> Pinocchio velocity index
  std::vector<int> input;  // input -> twbr coordinate
};

Problem read_model(const std::string &path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  Problem p;
  std::vector<std::pair<int, int>> coord_of;  // (joint id, twbr coordinate)
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string what;
    s >> what;
    if (what == "gravity") {
      Eigen::Vector3d g;
      s >> g[0] >> g[1] >> g[2];
      p.model.gravity.linear(g);
    } else if (what == "joint") {
      std::string name, type;
      int parent, coord;
      s >> name >> parent >> type >> coord;
      Eigen::Matrix3d r, inertia;
      Eigen::Vector3d t, lever;
      double mass;
      for (int i = 0; i < 9; ++i) s >> r(i / 3, i % 3);
      s >> t[0] >> t[1] >> t[2] >> mass >> lever[0] >> lever[1] >> lever[2];
      for (int i = 0; i < 9; ++i) s >> inertia(i / 3, i % 3);
      if (!s) throw std::runtime_error(path + ": malformed joint line: " + line);
      const pinocchio::SE3 placement(r, t);
      pinocchio::JointIndex id;
      const auto par = static_cast<pinocchio::JointIndex>(parent);
      if (type == "RX") id = p.model.addJoint(par, pinocchio::JointModelRX(), placement, name);
      else if (type == "RY") id = p.model.addJoint(par, pinocchio::JointModelRY(), placement, name);
      else if (type == "RZ") id = p.model.addJoint(par, pinocchio::JointModelRZ(), placement, name);
      else if (type == "PX") id = p.model.addJoint(par, pinocchio::JointModelPX(), placement, name);
      else if (type == "PY") id = p.model.addJoint(par, pinocchio::JointModelPY(), placement, name);
      else if (type == "PZ") id = p.model.addJoint(par, pinocchio::JointModelPZ(), placement, name);
      else throw std::runtime_error(path + ": joint type " + type);
      p.model.appendBodyToJoint(id, pinocchio::Inertia(mass, lever, inertia),
                                pinocchio::SE3::Identity());
      coord_of.emplace_back(static_cast<int>(id), coord);
    } else if (what == "inputs") {
      int c;
      while (s >> c) p.input.push_back(c);
    } else if (!what.empty()) {
      throw std::runtime_error(path + ": unknown line: " + line);
    }
  }
  p.vidx.assign(p.model.nv, -1);
  for (auto [id, coord] : coord_of) {
    if (coord < 0 || coord >= p.model.nv) throw std::runtime_error(path + ": bad coordinate");
    p.vidx[coord] = p.model.joints[id].idx_v();
  }
  for (int v : p.vidx)
    if (v < 0) throw std::runtime_error(path + ": a coordinate has no joint");
  if (p.model.nq != p.model.nv) throw std::runtime_error(path + ": nq != nv");
  return p;
}

template <typename F>
double best_ns(int runs, std::size_t count, F &&pass) {
  double best = std::numeric_limits<double>::infinity();
  for (int r = 0; r < runs; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    pass();
    const auto t1 = std::chrono::steady_clock::now();
    const double ns = std::chrono::duration<double, std::nano>(t1 - t0).count();
    best = std::min(best, ns / static_cast<double>(count));
  }
  return best;
}

}  // namespace

int main(int argc, char **argv) {
  try {
    if (argc != 5) {
      std::cerr << "usage: harness MODEL.pin STATES OUT.bin RUNS\n";
      return 2;
    }
    const Problem p = read_model(argv[1]);
    const pinocchio::Model &model = p.model;
    const int n = model.nv;
    const int runs = std::stoi(argv[4]);
    std::ifstream in(argv[2]);
    std::size_t count;
    int sn, snu;
    if (!(in >> count >> sn >> snu) || sn != n || snu != static_cast<int>(p.input.size()))
      throw std::runtime_error(std::string(argv[2]) + ": sizes differ from the model's");
    std::vector<Eigen::VectorXd> qs(count, Eigen::VectorXd(n)), vs(count, Eigen::VectorXd(n)),
        taus(count, Eigen::VectorXd::Zero(n));
    for (std::size_t i = 0; i < count; ++i) {
      for (int c = 0; c < n; ++c) in >> qs[i][p.vidx[c]];
      for (int c = 0; c < n; ++c) in >> vs[i][p.vidx[c]];
      for (int k = 0; k < snu; ++k) {
        double u;
        in >> u;
        taus[i][p.vidx[p.input[k]]] += u;
      }
    }
    if (!in) throw std::runtime_error(std::string(argv[2]) + ": malformed states");

    pinocchio::Data data(model);
    // The outputs, in twbr's order, for the check before anything is timed.
    std::vector<double> out;
    out.reserve(count * static_cast<std::size_t>(n * (1 + 2 * n + snu)));
    for (std::size_t i = 0; i < count; ++i) {
      pinocchio::aba(model, data, qs[i], vs[i], taus[i]);
      for (int r = 0; r < n; ++r) out.push_back(data.ddq[p.vidx[r]]);
      pinocchio::computeABADerivatives(model, data, qs[i], vs[i], taus[i]);
      for (int r = 0; r < n; ++r)
        for (int c = 0; c < n; ++c) out.push_back(data.ddq_dq(p.vidx[r], p.vidx[c]));
      for (int r = 0; r < n; ++r)
        for (int c = 0; c < n; ++c) out.push_back(data.ddq_dv(p.vidx[r], p.vidx[c]));
      for (int r = 0; r < n; ++r)
        for (int k = 0; k < snu; ++k) out.push_back(data.Minv(p.vidx[r], p.vidx[p.input[k]]));
    }
    std::ofstream bin(argv[3], std::ios::binary);
    bin.write(reinterpret_cast<const char *>(out.data()),
              static_cast<std::streamsize>(out.size() * sizeof(double)));
    if (!bin) throw std::runtime_error(std::string(argv[3]) + ": cannot write");

    volatile double sink = 0.0;
    const double aba_ns = best_ns(runs, count, [&] {
      double s = 0.0;
      for (std::size_t i = 0; i < count; ++i) {
        pinocchio::aba(model, data, qs[i], vs[i], taus[i]);
        s += data.ddq[0];
      }
      sink = sink + s;
    });
    const double deriv_ns = best_ns(runs, count, [&] {
      double s = 0.0;
      for (std::size_t i = 0; i < count; ++i) {
        pinocchio::computeABADerivatives(model, data, qs[i], vs[i], taus[i]);
        s += data.ddq_dq(0, 0) + data.ddq_dv(0, 0) + data.Minv(0, 0);
      }
      sink = sink + s;
    });
    std::printf(
        "{\"nq\": %d, \"states\": %zu, \"runs\": %d, \"aba_ns\": %.3f, "
        "\"aba_derivatives_ns\": %.3f, \"pinocchio\": \"%s\", \"eigen\": \"%d.%d.%d\", "
        "\"compiler\": \"%s\", \"sink\": \"%g\"}\n",
        n, count, runs, aba_ns, deriv_ns, PINOCCHIO_VERSION, EIGEN_WORLD_VERSION,
        EIGEN_MAJOR_VERSION, EIGEN_MINOR_VERSION, __VERSION__, static_cast<double>(sink));
    return 0;
  } catch (const std::exception &e) {
    std::cerr << "harness: " << e.what() << "\n";
    return 1;
  }
}
