// The Pinocchio side of `cargo xtask bench-peers` (its Pinocchio section): `aba` and
// `computeABADerivatives` of Pinocchio (C++, its templates instantiated here, with the
// flags of this file's build) at the states `python -m twbr_compare.pinocchio_bench` wrote.
//
//   harness MODEL.pin STATES OUT.bin RUNS
//
// MODEL.pin: `gravity gx gy gz`, one `joint NAME PARENT TYPE R(9) t(3) mass lever(3) I(9)`
// line per joint in Pinocchio's order (joint k has velocity index k − 1), `map T(n×n)`:
// Pinocchio's coordinates and rates from twbr's, q = T q_twbr and v = T q̇_twbr (a
// permutation, or the change from absolute to relative angles), and `inputs E(n×nu)`:
// Pinocchio's joint torques of the inputs, τ = E u (both row-major). STATES: `count n nu`,
// then q, q̇ (twbr's coordinates), u per line. Writes to OUT.bin, per state and in twbr's
// coordinates (T⁻¹ q̈, T⁻¹ ∂q̈/∂q T, T⁻¹ ∂q̈/∂v T, T⁻¹ M⁻¹ E), as little-endian doubles:
// q̈ (n), ∂q̈/∂q (n×n, row-major), ∂q̈/∂q̇ (n×n), ∂q̈/∂u (n×nu); prints one JSON line: the
// best over RUNS runs of one pass over all states, in ns per state, of each function.
// q, v and τ are formed in Pinocchio's coordinates before the timed loops.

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
  Eigen::MatrixXd map;     // Pinocchio's coordinates from twbr's
  Eigen::MatrixXd inputs;  // Pinocchio's torques from the inputs
};

Eigen::MatrixXd read_matrix(std::istringstream &s, int rows, int cols) {
  Eigen::MatrixXd m(rows, cols);
  for (int i = 0; i < rows * cols; ++i) s >> m(i / cols, i % cols);
  return m;
}

Problem read_model(const std::string &path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  Problem p;
  std::string line;
  bool have_map = false, have_inputs = false;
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
      int parent;
      s >> name >> parent >> type;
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
      if (p.model.joints[id].idx_v() != static_cast<int>(id) - 1)
        throw std::runtime_error(path + ": joint " + name + " is not at velocity index id − 1");
      p.model.appendBodyToJoint(id, pinocchio::Inertia(mass, lever, inertia),
                                pinocchio::SE3::Identity());
    } else if (what == "map") {
      p.map = read_matrix(s, p.model.nv, p.model.nv);
      have_map = static_cast<bool>(s);
    } else if (what == "inputs") {
      int nu;
      s >> nu;
      p.inputs = read_matrix(s, p.model.nv, nu);
      have_inputs = static_cast<bool>(s);
    } else if (!what.empty()) {
      throw std::runtime_error(path + ": unknown line: " + line);
    }
  }
  if (!have_map || !have_inputs) throw std::runtime_error(path + ": no map or no inputs line");
  if (p.model.nq != p.model.nv) throw std::runtime_error(path + ": nq != nv");
  if (p.map.fullPivLu().rank() != p.model.nv) throw std::runtime_error(path + ": singular map");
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
    const int nu = static_cast<int>(p.inputs.cols());
    std::ifstream in(argv[2]);
    std::size_t count;
    int sn, snu;
    if (!(in >> count >> sn >> snu) || sn != n || snu != nu)
      throw std::runtime_error(std::string(argv[2]) + ": sizes differ from the model's");
    std::vector<Eigen::VectorXd> qs(count), vs(count), taus(count);
    Eigen::VectorXd q(n), v(n), u(nu);
    for (std::size_t i = 0; i < count; ++i) {
      for (int c = 0; c < n; ++c) in >> q[c];
      for (int c = 0; c < n; ++c) in >> v[c];
      for (int k = 0; k < nu; ++k) in >> u[k];
      qs[i] = p.map * q;
      vs[i] = p.map * v;
      taus[i] = p.inputs * u;
    }
    if (!in) throw std::runtime_error(std::string(argv[2]) + ": malformed states");

    pinocchio::Data data(model);
    const Eigen::MatrixXd back = p.map.inverse();  // twbr's coordinates from Pinocchio's
    // The outputs, in twbr's coordinates, for the check before anything is timed.
    std::vector<double> out;
    out.reserve(count * static_cast<std::size_t>(n * (1 + 2 * n + nu)));
    auto put = [&out](const Eigen::MatrixXd &m) {
      for (int r = 0; r < m.rows(); ++r)
        for (int c = 0; c < m.cols(); ++c) out.push_back(m(r, c));
    };
    for (std::size_t i = 0; i < count; ++i) {
      pinocchio::aba(model, data, qs[i], vs[i], taus[i]);
      put(back * data.ddq);
      pinocchio::computeABADerivatives(model, data, qs[i], vs[i], taus[i]);
      put(back * data.ddq_dq * p.map);
      put(back * data.ddq_dv * p.map);
      // M⁻¹ is the upper triangle only in some versions; its symmetric whole.
      const Eigen::MatrixXd minv = data.Minv.selfadjointView<Eigen::Upper>();
      put(back * minv * p.inputs);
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
