#include "gearvib/studies/calibration.hpp"

#include <cmath>
#include <map>
#include <stdexcept>

#include <Eigen/Dense>

#include "gearvib/lumped/system.hpp"

namespace gearvib::studies {

namespace {

/// The rigid-body motions of each connected set of solids on the fitted coordinates: the input
/// pinion, each counter-shaft with its gear and pinion, the output gear (bodies as `train`).
Eigen::MatrixXd rigid_motions(const lumped::GearTrain& train, const fem::Solution& fe) {
  const int n_bodies = static_cast<int>(train.bodies.size());
  std::vector<std::vector<int>> pieces;
  pieces.push_back({0});
  for (int i = 0; i < static_cast<int>(train.shafts.size()); ++i) pieces.push_back({2 * i + 1, 2 * i + 2});
  pieces.push_back({n_bodies - 1});
  std::vector<int> offset(static_cast<std::size_t>(n_bodies), -1);
  for (int b = 0; b < n_bodies; ++b)
    for (std::size_t r = 0; r < fe.coordinates.size(); ++r)
      if (fe.coordinates[r].label == train.bodies[b].name + ".u_x") offset[static_cast<std::size_t>(b)] = static_cast<int>(r);
  Eigen::MatrixXd rigid = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(fe.coordinates.size()), 6 * static_cast<Eigen::Index>(pieces.size()));
  for (std::size_t p = 0; p < pieces.size(); ++p) {
    const Eigen::Vector3d c0 = train.bodies[pieces[p].front()].centre;
    for (const int b : pieces[p]) {
      const int o = offset[static_cast<std::size_t>(b)];
      if (o < 0) throw std::invalid_argument("the FE solution has no coordinates of body " + train.bodies[b].name);
      const Eigen::Vector3d d = train.bodies[b].centre - c0;
      for (int k = 0; k < 3; ++k) {
        const auto col = static_cast<Eigen::Index>(6 * p + k);
        rigid(o + k, col) = 1.0;                            // translation a_k
        Eigen::Vector3d axis = Eigen::Vector3d::Unit(k);    // rotation θ_k: u = θ × d, θ_b = θ
        rigid.block<3, 1>(o, col + 3) = axis.cross(d);
        rigid(o + 3 + k, col + 3) = 1.0;
      }
    }
  }
  return rigid;
}

}  // namespace

SolidStiffness solid_stiffness(const fem::Solution& fe, const lumped::GearTrain& train) {
  const auto n_fit = static_cast<Eigen::Index>(fe.coordinates.size());
  const Eigen::MatrixXd& k = fe.condensed_stiffness;
  if (k.rows() < n_fit || k.rows() != n_fit + 6 * static_cast<Eigen::Index>(fe.teeth_node_offset.size()))
    throw std::invalid_argument("solid_stiffness(): the FE solve has no condensed stiffness (SolveOptions::condense)");
  SolidStiffness s;
  const Eigen::Index n_t = k.rows() - n_fit;
  s.structure = k.topLeftCorner(n_fit, n_fit);
  s.mesh_compliance.assign(train.meshes.size(), 0.0);
  s.disc_compliance.assign(train.bodies.size(), 0.0);
  if (n_t > 0) {
    // The teeth nodes carry no spring but the mesh's: condense them out, and each mesh's w on
    // them gives the discs' compliance in series with k_m.
    const Eigen::LDLT<Eigen::MatrixXd> k_tt(k.bottomRightCorner(n_t, n_t));
    s.structure -= k.topRightCorner(n_fit, n_t) * k_tt.solve(k.bottomLeftCorner(n_t, n_fit));
    for (std::size_t i = 0; i < train.meshes.size(); ++i) {
      for (int side = 0; side < 2; ++side) {
        const std::size_t b = 2 * i + static_cast<std::size_t>(side);
        Eigen::VectorXd w = Eigen::VectorXd::Zero(n_t);
        w.segment<6>(fe.teeth_node_offset.at(b) - n_fit) = side == 0 ? train.meshes[i].coupling.head<6>() : train.meshes[i].coupling.tail<6>();
        s.disc_compliance[b] = w.dot(k_tt.solve(w));
      }
      s.mesh_compliance[i] = s.disc_compliance[2 * i] + s.disc_compliance[2 * i + 1];
    }
  }
  // Exact rigid-body invariance: K ← P K P with P the orthogonal projector off the rigid motions.
  const Eigen::MatrixXd rigid = rigid_motions(train, fe);
  // Against the whole condensed matrix: the hub-level structure alone vanishes on n = 1.
  s.rigid_residual = (s.structure * rigid).norm() / std::max(k.norm() * rigid.norm(), 1e-300);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(rigid);
  const Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(rigid.rows(), rigid.cols());
  const Eigen::MatrixXd p = Eigen::MatrixXd::Identity(n_fit, n_fit) - q * q.transpose();
  s.structure = p * s.structure * p;
  s.structure = 0.5 * (s.structure + s.structure.transpose()).eval();
  return s;
}

lumped::Calibration make_calibration(const fem::Solution& fe, const lumped::GearTrain& train, const std::string& origin) {
  const auto n = static_cast<Eigen::Index>(fe.coordinates.size());
  if (fe.calibrated_structure.rows() != n || fe.teeth_transfer.size() != train.bodies.size())
    throw std::invalid_argument("make_calibration(): the FE solve has no calibrated stiffness (SolveOptions::condense)");
  lumped::Calibration c;
  c.origin = origin;
  for (const auto& co : fe.coordinates) c.coordinates.push_back(co.label);
  // Without its meshes the structure keeps the free motions the bearings leave (each connected
  // set of solids turning about its axis, tilts without tilt bearings): the null space of the
  // lumped model's mesh-free stiffness with elastic two-node shafts, the same bearings. Make it
  // exact, as the FE solids' rigid motions are.
  lumped::GearTrain elastic = train;
  for (auto& shaft : elastic.shafts) shaft.model = lumped::ShaftModel::timoshenko, shaft.elements = 1;
  elastic.calibration.reset();
  const lumped::System bare = lumped::assemble(elastic);
  Eigen::MatrixXd k0 = lumped::stiffness_without_meshes(elastic);
  if (k0.rows() != n) throw std::invalid_argument("make_calibration(): the FE coordinates are not the train's");
  double length = 0.0;  // rotations scaled by a body radius, as lumped::structural_rigid_modes() does
  for (const auto& body : train.bodies) length += body.pitch_radius / static_cast<double>(train.bodies.size());
  Eigen::VectorXd scaling = Eigen::VectorXd::Ones(n);
  for (Eigen::Index r = 0; r < n; ++r)
    if (bare.coordinates[static_cast<std::size_t>(r)].family == lumped::Family::torsional ||
        bare.coordinates[static_cast<std::size_t>(r)].family == lumped::Family::tilt)
      scaling(r) = 1.0 / length;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scaling.asDiagonal() * k0 * scaling.asDiagonal());
  const double top = eig.eigenvalues().cwiseAbs().maxCoeff();
  std::vector<Eigen::Index> free;
  for (Eigen::Index r = 0; r < n; ++r)
    if (eig.eigenvalues()(r) <= 1e-10 * top) free.push_back(r);
  Eigen::MatrixXd null(n, static_cast<Eigen::Index>(free.size()));
  for (std::size_t k = 0; k < free.size(); ++k) null.col(static_cast<Eigen::Index>(k)) = scaling.asDiagonal() * eig.eigenvectors().col(free[k]);
  Eigen::MatrixXd p = Eigen::MatrixXd::Identity(n, n);
  if (null.cols() > 0) {
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(null);
    const Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(n, null.cols());
    p -= q * q.transpose();
  }
  c.structure = p * fe.calibrated_structure * p;
  c.structure = (0.5 * (c.structure + c.structure.transpose())).eval();
  for (int b = 0; b < static_cast<int>(train.bodies.size()); ++b) {
    lumped::CalibratedBody body;
    body.name = train.bodies[static_cast<std::size_t>(b)].name;
    const Eigen::Vector3d d = train.meshes[static_cast<std::size_t>(b / 2)].pitch_point - train.bodies[static_cast<std::size_t>(b)].centre;
    body.patch_angle = std::atan2(d.z(), d.y());
    body.transfer = fe.teeth_transfer[static_cast<std::size_t>(b)];
    body.compliance = fe.teeth_compliance[static_cast<std::size_t>(b)];
    c.bodies.push_back(body);
  }
  return c;
}

}  // namespace gearvib::studies
