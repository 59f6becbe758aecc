#include "common/mechanism/mechanism.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/SparseLU>

#include "common/error.hpp"
#include "common/toml_reader.hpp"

namespace gmp {

namespace {

using Eigen::MatrixXd;
using Eigen::RowVectorXd;
using Eigen::Vector2d;
using Eigen::VectorXd;
using toml_input::fmt;
using Triplets = std::vector<Eigen::Triplet<double>>;

Vector2d perp(const Vector2d& a) { return {-a.y(), a.x()}; }
Vector2d unit(double angle) { return {std::cos(angle), std::sin(angle)}; }
/// x reduced to (−π, π].
double wrap(double x) { return std::remainder(x, 2.0 * M_PI); }

/// ∂angle(t)/∂t and ∂²angle(t)/∂t² for the direction angle of a vector t.
void angle_derivatives(const Vector2d& t, Eigen::RowVector2d& g, Eigen::Matrix2d& H) {
  const double n = t.squaredNorm();
  g << -t.y() / n, t.x() / n;
  const double xy = 2.0 * t.x() * t.y() / (n * n), d = (t.y() * t.y() - t.x() * t.x()) / (n * n);
  H << xy, d, d, -xy;
}

}  // namespace

struct Mechanism::Impl {
  struct Body {
    BodySpec::Type type;
    int dof0 = 0, ndof = 0;
    std::unique_ptr<AncfBeam> beam;       ///< ANCF beams
    std::unique_ptr<HermiteBeam> linear;  ///< linear beams: lateral DOFs, then u
    Vector2d start{0, 0}, e{1, 0};        ///< linear beams: reference line
    int u_dof() const { return dof0 + ndof - 1; }
  };
  struct Frame {
    enum class Kind { ground, rigid, point_mass, beam, beam_sliding } kind = Kind::ground;
    int body = -1;
    Vector2d c{0, 0};  ///< ground: position; rigid: point in the body frame
    double s = 0.0;    ///< beam: arc length
    int s_dof = -1;    ///< beam_sliding: the DOF holding the arc length
  };
  /// A frame evaluated at q: position, angle and their first two derivatives in its own DOFs.
  struct FrameValue {
    std::vector<int> dofs;
    Vector2d p;
    MatrixXd P;  ///< 2 × k
    bool has_angle = false;
    double alpha = 0.0;
    RowVectorXd A;  ///< 1 × k
    MatrixXd Hp[2], Ha;
  };
  struct Constraint {
    enum class Kind { coincide, angle, prismatic_perp, prismatic_axial, drive } kind;
    int a = -1, b = -1;  ///< frames
    double offset = 0.0, axis = 0.0;
    int coord = -1;  ///< coordinate whose DOF enters (or that a drive imposes)
    int row = 0;
    std::string what;  ///< for messages: "joint A", "drive of phi1"
    int rows() const { return kind == Kind::coincide ? 2 : 1; }
  };
  struct ConstraintValue {
    std::vector<int> dofs;
    VectorXd phi;
    MatrixXd J;
    std::vector<MatrixXd> H;  ///< per row, k × k
  };
  struct Coord {
    CoordinateSpec spec;
    int dof = -1, joint = -1, drive_row = -1;
    std::vector<double>
        breaks;  ///< a sliding joint's coordinate: the beam's element nodes inside it
  };
  struct Load {
    LoadSpec spec;
    int frame = -1;
  };
  struct Spring {
    ForceElementSpec spec;
    int a = -1, b = -1;
  };
  /// A spring-damper's generalized force Q on its local DOFs, and −∂Q/∂q, −∂Q/∂q̇ (when asked).
  void eval_spring(const Spring& sp, const VectorXd& q, const VectorXd& v, std::vector<int>& dofs,
                   VectorXd& Q, MatrixXd* Kq, MatrixXd* Cv) const {
    FrameValue fa, fb;
    eval_frame(sp.a, q, fa);
    eval_frame(sp.b, q, fb);
    const int ka = static_cast<int>(fa.dofs.size()), kb = static_cast<int>(fb.dofs.size()),
              k = ka + kb;
    dofs = fa.dofs;
    dofs.insert(dofs.end(), fb.dofs.begin(), fb.dofs.end());
    MatrixXd D = MatrixXd::Zero(2, k);
    D.leftCols(ka) = -fa.P;
    D.middleCols(ka, kb) = fb.P;
    VectorXd vl(k);
    for (int i = 0; i < k; ++i) vl(i) = v(dofs[i]);
    const Vector2d d = fb.p - fa.p, dd = D * vl;
    const double l = d.norm();
    const Vector2d u = d / l;
    const double N = sp.spec.stiffness * (l - sp.spec.rest_length) + sp.spec.damping * u.dot(dd);
    Q = -N * D.transpose() * u;
    if (!Kq) return;
    MatrixXd Hu[2];  // ∂²(p_b − p_a)_i
    for (int i = 0; i < 2; ++i) {
      Hu[i] = MatrixXd::Zero(k, k);
      Hu[i].topLeftCorner(ka, ka) = -fa.Hp[i];
      Hu[i].block(ka, ka, kb, kb) = fb.Hp[i];
    }
    const Eigen::Matrix2d Pperp = (Eigen::Matrix2d::Identity() - u * u.transpose()) / l;
    const VectorXd Dtu = D.transpose() * u;
    // ∂(u·ḋ)/∂q = ḋᵀ (I − uuᵀ)/ℓ D + Σ_i u_i (Hd_i v)ᵀ
    const RowVectorXd dldot = dd.transpose() * Pperp * D + u(0) * (Hu[0] * vl).transpose() +
                              u(1) * (Hu[1] * vl).transpose();
    *Kq = Dtu * (sp.spec.stiffness * Dtu.transpose() + sp.spec.damping * dldot) +
          N * (u(0) * Hu[0] + u(1) * Hu[1] + D.transpose() * Pperp * D);
    *Cv = sp.spec.damping * Dtu * Dtu.transpose();
  }
  struct Output {
    OutputSpec spec;
    int coord = -1, point = -1, frame = -1, rotor = -1, from = -1, to = -1;
    std::vector<int> chain;
    double reference = 0.0;  ///< value at t = 0 subtracted (displacement, chord deflection)
  };

  std::vector<Body> bodies;
  std::map<std::string, int> body_index;
  std::vector<Frame> frames;
  std::vector<Constraint> cons;
  std::vector<Coord> coords;
  std::map<std::string, int> coord_index;
  std::vector<Load> loads;
  std::vector<Spring> springs;
  std::vector<Output> outputs;
  Sparse M, M_abs;                   ///< constant mass matrix and its absolute values
  std::vector<Sparse> linear_K_abs;  ///< per body: |K| of a linear beam (else empty)
  VectorXd gravity_force;
  bool has_gravity = false;  ///< a gravity that is not zero (the first of load_info's loads)
  VectorXd q0, v0;
  int n = 0;

  // ---- frames --------------------------------------------------------------------------
  int add_frame(const MechanismSpec& spec, const std::string& name, int s_dof = -1) {
    frames.push_back(make_frame(spec, name, s_dof));
    return static_cast<int>(frames.size()) - 1;
  }

  Frame make_frame(const MechanismSpec& spec, const std::string& name, int s_dof = -1) const {
    Frame f;
    std::string body = name, point;
    double s = -1.0;
    if (const size_t at = name.find('@'); at != std::string::npos) {
      body = name.substr(0, at);
      s = std::stod(name.substr(at + 1));
    } else if (const size_t dot = name.find('.'); dot != std::string::npos) {
      body = name.substr(0, dot);
      point = name.substr(dot + 1);
    }
    if (body == "ground") {
      f.kind = Frame::Kind::ground;
      if (!point.empty()) {
        const auto it = spec.ground_points.find(point);
        GMP_VERIFY(it != spec.ground_points.end(),
                   "unknown ground point in frame \"" << name << "\"");
        f.c = {it->second[0], it->second[1]};
      }
    } else {
      const auto it = body_index.find(body);
      GMP_VERIFY(it != body_index.end(), "unknown body in frame \"" << name << "\"");
      f.body = it->second;
      const BodySpec& b = spec.bodies[f.body];
      switch (b.type) {
        case BodySpec::Type::rigid:
          f.kind = Frame::Kind::rigid;
          if (!point.empty()) {
            const auto p = b.points.find(point);
            GMP_VERIFY(p != b.points.end(), "unknown point in frame \"" << name << "\"");
            f.c = {p->second[0], p->second[1]};
          }
          break;
        case BodySpec::Type::point_mass:
          f.kind = Frame::Kind::point_mass;
          break;
        case BodySpec::Type::beam:
          f.kind = s_dof >= 0 ? Frame::Kind::beam_sliding : Frame::Kind::beam;
          f.s_dof = s_dof;
          if (point == "start") s = 0.0;
          if (point == "end") s = b.section.length;
          if (point == "mid") s = 0.5 * b.section.length;
          GMP_VERIFY(
              s_dof >= 0 || (s >= 0.0 && s <= b.section.length),
              "frame \"" << name << "\": a beam point is start, end, mid or @S with 0 <= S <= L");
          f.s = s;
          break;
      }
    }
    return f;
  }

  void eval_frame(int index, const VectorXd& q, FrameValue& out) const {
    eval_frame(frames[index], q, out);
  }

  /// Adds `scale` times load l's generalized force at q to Q.
  void add_load(const Load& l, const VectorXd& q, double scale, VectorXd& Q) const {
    FrameValue f;
    eval_frame(l.frame, q, f);
    VectorXd local;
    if (l.spec.type == LoadSpec::Type::force)
      local = f.P.transpose() * (scale * Vector2d(l.spec.force[0], l.spec.force[1]));
    else
      local = (scale * l.spec.moment) * f.A.transpose();
    for (size_t i = 0; i < f.dofs.size(); ++i) Q(f.dofs[i]) += local(i);
  }

  /// ∂(the load's generalized force at unit amplitude)/∂q on the frame's DOFs f.dofs.
  MatrixXd load_tangent(const Load& l, const VectorXd& q, FrameValue& f) const {
    eval_frame(l.frame, q, f);
    if (l.spec.type == LoadSpec::Type::force)
      return l.spec.force[0] * f.Hp[0] + l.spec.force[1] * f.Hp[1];
    return l.spec.moment * f.Ha;
  }

  void eval_frame(const Frame& f, const VectorXd& q, FrameValue& out) const {
    out.dofs.clear();
    switch (f.kind) {
      case Frame::Kind::ground:
        out.p = f.c;
        out.P.resize(2, 0);
        out.has_angle = true;
        out.alpha = 0.0;
        out.A.resize(0);
        out.Hp[0].resize(0, 0), out.Hp[1].resize(0, 0), out.Ha.resize(0, 0);
        return;
      case Frame::Kind::rigid: {
        const int d = bodies[f.body].dof0;
        out.dofs = {d, d + 1, d + 2};
        const double phi = q(d + 2);
        const Vector2d Rc(std::cos(phi) * f.c.x() - std::sin(phi) * f.c.y(),
                          std::sin(phi) * f.c.x() + std::cos(phi) * f.c.y());
        out.p = q.segment<2>(d) + Rc;
        out.P = MatrixXd::Zero(2, 3);
        out.P(0, 0) = out.P(1, 1) = 1.0;
        out.P.col(2) = perp(Rc);
        for (int i = 0; i < 2; ++i) {
          out.Hp[i] = MatrixXd::Zero(3, 3);
          out.Hp[i](2, 2) = -Rc(i);
        }
        out.has_angle = true;
        out.alpha = phi;
        out.A = RowVectorXd::Zero(3);
        out.A(2) = 1.0;
        out.Ha = MatrixXd::Zero(3, 3);
        return;
      }
      case Frame::Kind::point_mass: {
        const int d = bodies[f.body].dof0;
        out.dofs = {d, d + 1};
        out.p = q.segment<2>(d);
        out.P = MatrixXd::Identity(2, 2);
        out.Hp[0] = out.Hp[1] = MatrixXd::Zero(2, 2);
        out.has_angle = false;
        out.A = RowVectorXd::Zero(2);
        out.Ha = MatrixXd::Zero(2, 2);
        return;
      }
      case Frame::Kind::beam:
      case Frame::Kind::beam_sliding: {
        if (bodies[f.body].linear) return eval_linear_beam(f, q, out);
        const AncfBeam& beam = *bodies[f.body].beam;
        const bool sliding = f.kind == Frame::Kind::beam_sliding;
        const double s = sliding ? q(f.s_dof) : f.s;
        double xi = 0.0;
        const int e = beam.locate(s, &xi);
        const int d = bodies[f.body].dof0 + 4 * e, k = sliding ? 9 : 8;
        for (int j = 0; j < 8; ++j) out.dofs.push_back(d + j);
        if (sliding) out.dofs.push_back(f.s_dof);
        const AncfBeam::Vec8 ev = q.segment<8>(d);
        const AncfBeam::Mat28 S0 = beam.shape(xi, 0), S1 = beam.shape(xi, 1);
        const Vector2d t = S1 * ev;
        out.p = S0 * ev;
        out.P = MatrixXd::Zero(2, k);
        out.P.leftCols(8) = S0;
        out.has_angle = true;
        out.alpha = std::atan2(t.y(), t.x());
        Eigen::RowVector2d g;
        Eigen::Matrix2d H;
        angle_derivatives(t, g, H);
        MatrixXd T = MatrixXd::Zero(2, k);  // ∂t/∂(e, s)
        T.leftCols(8) = S1;
        for (int i = 0; i < 2; ++i) out.Hp[i] = MatrixXd::Zero(k, k);
        out.Ha = MatrixXd::Zero(k, k);
        if (sliding) {
          const AncfBeam::Mat28 S2 = beam.shape(xi, 2), S3 = beam.shape(xi, 3);
          const Vector2d ts = S2 * ev, tss = S3 * ev;
          out.P.col(8) = t;
          T.col(8) = ts;
          for (int i = 0; i < 2; ++i) {
            out.Hp[i].block(0, 8, 8, 1) = S1.row(i).transpose();
            out.Hp[i].block(8, 0, 1, 8) = S1.row(i);
            out.Hp[i](8, 8) = ts(i);
            // Σ_i g_i ∂²t_i/∂(e, s)²
            out.Ha.block(0, 8, 8, 1) += g(i) * S2.row(i).transpose();
            out.Ha.block(8, 0, 1, 8) += g(i) * S2.row(i);
            out.Ha(8, 8) += g(i) * tss(i);
          }
        }
        out.A = g * T;
        out.Ha += T.transpose() * H * T;
        return;
      }
    }
  }

  /// A point of a linear beam: p = start + (s + u) e + w(s) n, angle = angle(e) + atan w'(s).
  void eval_linear_beam(const Frame& f, const VectorXd& q, FrameValue& out) const {
    const Body& b = bodies[f.body];
    const bool sliding = f.kind == Frame::Kind::beam_sliding;
    const double s = sliding ? q(f.s_dof) : f.s;
    const SliderRows r = b.linear->slider_rows(s);  // rows w, w' and their s-derivatives
    const int d = b.dof0 + r.first_dof, k = sliding ? 6 : 5;
    out.dofs = {d, d + 1, d + 2, d + 3, b.u_dof()};
    if (sliding) out.dofs.push_back(f.s_dof);
    const Eigen::Vector4d de = q.segment<4>(d);
    const Vector2d e = b.e, n = perp(e);
    const double w = r.B.row(0).dot(de), wp = r.B.row(1).dot(de), wpp = r.B_theta.row(1).dot(de),
                 wppp = r.B_theta2.row(1).dot(de);
    out.p = b.start + (s + q(b.u_dof())) * e + w * n;
    out.P = MatrixXd::Zero(2, k);
    for (int j = 0; j < 4; ++j) out.P.col(j) = r.B(0, j) * n;
    out.P.col(4) = e;
    // ∇w', ∇²w' in the local DOFs.
    RowVectorXd gw = RowVectorXd::Zero(k);
    gw.head(4) = r.B.row(1);
    MatrixXd hw = MatrixXd::Zero(k, k);
    for (int i = 0; i < 2; ++i) out.Hp[i] = MatrixXd::Zero(k, k);
    if (sliding) {
      out.P.col(5) = e + wp * n;
      gw(5) = wpp;
      hw.block(0, 5, 4, 1) = r.B_theta.row(1).transpose();
      hw.block(5, 0, 1, 4) = r.B_theta.row(1);
      hw(5, 5) = wppp;
      for (int i = 0; i < 2; ++i) {
        out.Hp[i].block(0, 5, 4, 1) = n(i) * r.B_theta.row(0).transpose();
        out.Hp[i].block(5, 0, 1, 4) = n(i) * r.B_theta.row(0);
        out.Hp[i](5, 5) = n(i) * wpp;
      }
    }
    const double c = 1.0 / (1.0 + wp * wp);  // d atan(x)/dx, and its derivative −2x c²
    out.has_angle = true;
    out.alpha = std::atan2(e.y(), e.x()) + std::atan(wp);
    out.A = c * gw;
    out.Ha = (-2.0 * wp * c * c) * gw.transpose() * gw + c * hw;
  }

  // ---- constraints ---------------------------------------------------------------------
  void eval_constraint(const Constraint& c, double t, const VectorXd& q, bool want_h,
                       ConstraintValue& out) const {
    const int m = c.rows();
    out.phi.resize(m);
    if (c.kind == Constraint::Kind::drive) {
      out.dofs = {coords[c.coord].dof};
      out.J = MatrixXd::Ones(1, 1);
      double f[3];
      coords[c.coord].spec.motion.evaluate(t, f);
      out.phi(0) = q(out.dofs[0]) - f[0];
      if (want_h) out.H.assign(1, MatrixXd::Zero(1, 1));
      return;
    }
    FrameValue fa, fb;
    eval_frame(c.a, q, fa);
    eval_frame(c.b, q, fb);
    const int ka = static_cast<int>(fa.dofs.size()), kb = static_cast<int>(fb.dofs.size());
    const int theta = c.coord >= 0 ? ka + kb : -1, k = ka + kb + (c.coord >= 0 ? 1 : 0);
    out.dofs = fa.dofs;
    out.dofs.insert(out.dofs.end(), fb.dofs.begin(), fb.dofs.end());
    if (c.coord >= 0) out.dofs.push_back(coords[c.coord].dof);
    out.J = MatrixXd::Zero(m, k);
    if (want_h) out.H.assign(m, MatrixXd::Zero(k, k));
    // D = ∂(p_b − p_a)/∂q, and the angle of a, both in the local DOFs.
    MatrixXd D = MatrixXd::Zero(2, k);
    D.leftCols(ka) = -fa.P;
    D.middleCols(ka, kb) = fb.P;
    auto Hd = [&](int i) {  // ∂²(p_b − p_a)_i
      MatrixXd H = MatrixXd::Zero(k, k);
      H.topLeftCorner(ka, ka) = -fa.Hp[i];
      H.block(ka, ka, kb, kb) = fb.Hp[i];
      return H;
    };
    const Vector2d d = fb.p - fa.p;
    switch (c.kind) {
      case Constraint::Kind::coincide:
        out.phi = d;
        out.J = D;
        if (want_h) out.H[0] = Hd(0), out.H[1] = Hd(1);
        return;
      case Constraint::Kind::angle: {
        const double th = c.coord >= 0 ? q(coords[c.coord].dof) : 0.0;
        out.phi(0) = wrap(fb.alpha - fa.alpha - c.offset - th);
        out.J.block(0, 0, 1, ka) = -fa.A;
        out.J.block(0, ka, 1, kb) = fb.A;
        if (theta >= 0) out.J(0, theta) = -1.0;
        if (want_h) {
          out.H[0].topLeftCorner(ka, ka) = -fa.Ha;
          out.H[0].block(ka, ka, kb, kb) = fb.Ha;
        }
        return;
      }
      case Constraint::Kind::prismatic_perp:
      case Constraint::Kind::prismatic_axial: {
        const Vector2d u = unit(fa.alpha + c.axis), nrm = perp(u);
        RowVectorXd A = RowVectorXd::Zero(k);
        A.head(ka) = fa.A;
        MatrixXd Ha = MatrixXd::Zero(k, k);
        Ha.topLeftCorner(ka, ka) = fa.Ha;
        const RowVectorXd uD = u.transpose() * D, nD = nrm.transpose() * D;
        const double ud = u.dot(d), nd = nrm.dot(d);
        if (c.kind == Constraint::Kind::prismatic_perp) {
          out.phi(0) = nd;
          out.J.row(0) = nD - ud * A;
          if (want_h)
            out.H[0] = nrm(0) * Hd(0) + nrm(1) * Hd(1) - A.transpose() * uD - uD.transpose() * A -
                       nd * A.transpose() * A - ud * Ha;
        } else {
          out.phi(0) = ud - q(coords[c.coord].dof);
          out.J.row(0) = uD + nd * A;
          out.J(0, theta) -= 1.0;
          if (want_h)
            out.H[0] = u(0) * Hd(0) + u(1) * Hd(1) + A.transpose() * nD + nD.transpose() * A -
                       ud * A.transpose() * A + nd * Ha;
        }
        return;
      }
      case Constraint::Kind::drive:
        return;
    }
  }

  /// θ of a revolute (relative angle) or prismatic (slide along the axis) joint at q.
  double coordinate_value_from_geometry(const JointSpec& j, int fa, int fb,
                                        const VectorXd& q) const {
    FrameValue a, b;
    eval_frame(fa, q, a);
    eval_frame(fb, q, b);
    if (j.type == JointSpec::Type::revolute) return wrap(b.alpha - a.alpha);
    return unit(a.alpha + j.axis).dot(b.p - a.p);
  }
};

Mechanism::~Mechanism() = default;

Mechanism::Mechanism(const MechanismSpec& spec) : spec_(spec), impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  // 1.–3. Bodies, coordinates and the initial configuration (add_bodies).
  add_bodies();
  // 4.–5. Joints: their constraints and the initial values of their coordinates; the drives of
  //        the imposed coordinates (add_joints).
  add_joints();
  // 6. The start must satisfy every joint.
  {
    double size = 1.0;
    for (const BodySpec& b : spec_.bodies)
      size = std::max({size, b.section.length, std::abs(b.start[0]), std::abs(b.start[1]),
                       std::abs(b.centre[0]), std::abs(b.centre[1])});
    Impl::ConstraintValue cv;
    for (const Impl::Constraint& c : m.cons) {
      m.eval_constraint(c, 0.0, m.q0, false, cv);
      const double err = cv.phi.lpNorm<Eigen::Infinity>();
      if (err > 1e-9 * size)
        throw InputError(
            spec_.path + ": the configuration at t = 0 violates " + c.what + " by " + fmt(err) +
            " (positions in m, angles in rad): bodies must meet where their joints are");
    }
  }
  // 7. Constant matrices: mass and gravity.
  Triplets tm;
  m.gravity_force = VectorXd::Zero(n_dof_);
  m.has_gravity = spec_.gravity[0] != 0.0 || spec_.gravity[1] != 0.0;
  const Vector2d g(spec_.gravity[0], spec_.gravity[1]);
  for (size_t i = 0; i < spec_.bodies.size(); ++i) {
    const BodySpec& b = spec_.bodies[i];
    const Impl::Body& body = m.bodies[i];
    if (body.linear) {
      const HermiteBeam& beam = *body.linear;
      const Sparse& Ml = beam.mass();
      for (int k = 0; k < Ml.outerSize(); ++k)
        for (Sparse::InnerIterator it(Ml, k); it; ++it)
          tm.emplace_back(body.dof0 + it.row(), body.dof0 + it.col(), it.value());
      const double rhoA = b.material.density * b.material.area, le = beam.element_length();
      tm.emplace_back(body.u_dof(), body.u_dof(), rhoA * b.material.length);
      const double gn = g.dot(perp(body.e));
      const Eigen::Vector4d fe = gn * rhoA * le * Eigen::Vector4d(0.5, 1.0 / 12, 0.5, -1.0 / 12);
      for (int e = 0; e < b.material.elements; ++e)
        m.gravity_force.segment<4>(body.dof0 + 2 * e) += fe;
      m.gravity_force(body.u_dof()) += g.dot(body.e) * rhoA * b.material.length;
    } else if (b.type == BodySpec::Type::beam) {
      const AncfBeam& beam = *body.beam;
      const AncfBeam::Vec8 fg = beam.element_gravity(g);
      for (int e = 0; e < beam.elements(); ++e) {
        const int d = body.dof0 + 4 * e;
        m.gravity_force.segment<8>(d) += fg;
        for (int r = 0; r < 8; ++r)
          for (int c = 0; c < 8; ++c)
            if (beam.element_mass()(r, c) != 0.0)
              tm.emplace_back(d + r, d + c, beam.element_mass()(r, c));
      }
    } else {
      for (int r = 0; r < 2; ++r) {
        if (b.mass > 0) tm.emplace_back(body.dof0 + r, body.dof0 + r, b.mass);
        m.gravity_force(body.dof0 + r) += b.mass * g(r);
      }
      if (b.type == BodySpec::Type::rigid && b.inertia > 0)
        tm.emplace_back(body.dof0 + 2, body.dof0 + 2, b.inertia);
    }
  }
  m.M.resize(n_dof_, n_dof_);
  m.M.setFromTriplets(tm.begin(), tm.end());
  m.M.makeCompressed();
  m.M_abs = m.M.cwiseAbs();
  for (const Impl::Body& b : m.bodies)
    m.linear_K_abs.push_back(b.linear ? Sparse(b.linear->stiffness().cwiseAbs()) : Sparse());

  // 8. Loads and outputs.
  for (const LoadSpec& l : spec_.loads) m.loads.push_back({l, m.add_frame(spec_, l.frame)});
  for (const ForceElementSpec& fe : spec_.force_elements) {
    Impl::Spring sp{fe, m.add_frame(spec_, fe.a), m.add_frame(spec_, fe.b)};
    if (sp.spec.rest_length < 0)
      sp.spec.rest_length = (frame_position(fe.b, m.q0) - frame_position(fe.a, m.q0)).norm();
    Impl::FrameValue a, b;
    m.eval_frame(sp.a, m.q0, a);
    m.eval_frame(sp.b, m.q0, b);
    if ((b.p - a.p).norm() < 1e-9)
      throw InputError(spec_.path + ": force element " + fe.name +
                       ": its two points coincide at t = 0 (no direction)");
    m.springs.push_back(sp);
  }
  for (const OutputSpec& o : spec_.outputs) {
    Impl::Output out;
    out.spec = o;
    auto coord_of = [&](const std::string& name) {
      const auto it = m.coord_index.find(name);
      GMP_VERIFY(it != m.coord_index.end(), "output " << o.name << ": unknown coordinate " << name);
      return it->second;
    };
    if (!o.coordinate.empty()) out.coord = coord_of(o.coordinate);
    if (!o.point.empty()) out.point = m.add_frame(spec_, o.point);
    if (!o.frame.empty()) out.frame = m.add_frame(spec_, o.frame);
    if (!o.rotor.empty()) out.rotor = coord_of(o.rotor);
    if (!o.chord_from.empty()) out.from = m.add_frame(spec_, o.chord_from);
    if (!o.chord_to.empty()) out.to = m.add_frame(spec_, o.chord_to);
    for (const std::string& c : o.chain) out.chain.push_back(coord_of(c));
    m.outputs.push_back(out);
  }
  // Reference values at t = 0 for the outputs measured from the start.
  {
    std::vector<double> y(m.outputs.size());
    outputs(0.0, m.q0, VectorXd::Zero(n_dof_), VectorXd::Zero(n_rows_), y.data());
    for (size_t i = 0; i < m.outputs.size(); ++i) {
      const auto k = m.outputs[i].spec.kind;
      if (k == OutputSpec::Kind::displacement || k == OutputSpec::Kind::chord_deflection)
        m.outputs[i].reference = y[i];
    }
  }

  // 9. Consistent initial velocities: the imposed coordinates' speeds, the rest projected onto
  // the velocity constraints (the least-squares correction; zero when the drives start at rest).
  m.v0 = VectorXd::Zero(n_dof_);
  for (const Impl::Coord& co : m.coords)
    if (co.drive_row >= 0) {
      double f[3];
      co.spec.motion.evaluate(0.0, f);
      m.v0(co.dof) = f[1];
    }
  {
    Sparse B;
    VectorXd phi_t;
    constraint_jacobian(0.0, m.q0, B);
    constraint_rate(0.0, m.q0, phi_t);
    const VectorXd res = B * m.v0 + phi_t;
    if (res.lpNorm<Eigen::Infinity>() > 0.0) {
      const Sparse BBt = B * B.transpose();
      Eigen::SparseLU<Sparse> lu(BBt);
      if (lu.info() != Eigen::Success)
        throw InputError(spec_.path +
                         ": the joints and drives at t = 0 are not independent (a body held twice "
                         "the same way?), so their speeds cannot be made consistent");
      m.v0 -= B.transpose() * lu.solve(res);
    }
  }
}

/// Steps 1 to 3 of the constructor: the bodies and their DOFs, one massless DOF per rigid
/// coordinate, and the bodies' initial configuration.
void Mechanism::add_bodies() {
  Impl& m = *impl_;
  // 1. Bodies and their DOFs.
  for (const BodySpec& b : spec_.bodies) {
    Impl::Body body;
    body.type = b.type;
    body.dof0 = n_dof_;
    if (b.type == BodySpec::Type::beam && b.formulation == BodySpec::Formulation::linear) {
      body.linear = std::make_unique<HermiteBeam>(b.material);
      body.ndof = body.linear->n_dof() + 1;
      body.start = {b.start[0], b.start[1]};
      body.e = unit(b.angle);
    } else if (b.type == BodySpec::Type::beam) {
      body.beam = std::make_unique<AncfBeam>(b.section);
      body.ndof = body.beam->n_dof();
    } else {
      body.ndof = b.type == BodySpec::Type::rigid ? 3 : 2;
    }
    n_dof_ += body.ndof;
    m.body_index[b.name] = static_cast<int>(m.bodies.size());
    m.bodies.push_back(std::move(body));
  }
  // 2. One massless DOF per rigid coordinate.
  for (const CoordinateSpec& c : spec_.coordinates) {
    Impl::Coord co;
    co.spec = c;
    co.dof = n_dof_++;
    const auto j = std::find_if(spec_.joints.begin(), spec_.joints.end(),
                                [&](const JointSpec& js) { return js.name == c.joint; });
    GMP_VERIFY(j != spec_.joints.end(), "coordinate " << c.name << ": unknown joint " << c.joint);
    co.joint = static_cast<int>(j - spec_.joints.begin());
    m.coord_index[c.name] = static_cast<int>(m.coords.size());
    m.coords.push_back(co);
  }
  m.n = n_dof_;

  // 3. The initial configuration of the bodies.
  m.q0 = VectorXd::Zero(n_dof_);
  for (size_t i = 0; i < spec_.bodies.size(); ++i) {
    const BodySpec& b = spec_.bodies[i];
    const Impl::Body& body = m.bodies[i];
    if (body.beam)
      m.q0.segment(body.dof0, body.ndof) = body.beam->straight({b.start[0], b.start[1]}, b.angle);
    else if (body.linear)
      ;  // w = 0, u = 0: straight and at its reference
    else
      m.q0.segment<2>(body.dof0) << b.centre[0], b.centre[1];
    if (b.type == BodySpec::Type::rigid) m.q0(body.dof0 + 2) = b.angle;
  }
}

/// Steps 4 and 5 of the constructor: the joints' constraints and the initial values of their
/// coordinates, then the drives of the imposed coordinates.
void Mechanism::add_joints() {
  Impl& m = *impl_;
  auto push = [&](Impl::Constraint c) {
    c.row = n_rows_;
    n_rows_ += c.rows();
    m.cons.push_back(c);
  };
  for (size_t ji = 0; ji < spec_.joints.size(); ++ji) {
    const JointSpec& j = spec_.joints[ji];
    int coord = -1;
    for (size_t ci = 0; ci < m.coords.size(); ++ci)
      if (m.coords[ci].joint == static_cast<int>(ji)) coord = static_cast<int>(ci);
    const std::string what = "joint " + j.name;
    const int fa = m.add_frame(spec_, j.a);
    int fb;
    if (j.type == JointSpec::Type::sliding) {
      GMP_VERIFY(coord >= 0,
                 what << ": a sliding joint needs its coordinate (the arc length at the guide)");
      fb = m.add_frame(spec_, j.b, m.coords[coord].dof);
      // The arc length at the guide, from the straight beam at t = 0.
      const BodySpec& beam = spec_.bodies[m.frames[fb].body];
      Impl::FrameValue a;
      m.eval_frame(fa, m.q0, a);
      const double s0 = (a.p - Vector2d(beam.start[0], beam.start[1])).dot(unit(beam.angle));
      if (!(s0 >= 0.0 && s0 <= beam.section.length))
        throw InputError(spec_.path + ": " + what + ": the guide " + j.a + " lies at arc length " +
                         fmt(s0) + " m of beam " + beam.name + ", outside [0, " +
                         fmt(beam.section.length) + "] m");
      m.q0(m.coords[coord].dof) = s0;
      for (int k = 1; k < beam.section.elements; ++k)
        m.coords[coord].breaks.push_back(beam.section.length * k / beam.section.elements);
    } else {
      fb = m.add_frame(spec_, j.b);
    }
    Impl::FrameValue a, b;
    m.eval_frame(fa, m.q0, a);
    m.eval_frame(fb, m.q0, b);
    const bool both_angles = a.has_angle && b.has_angle;
    if (coord >= 0 && j.type != JointSpec::Type::sliding)
      m.q0(m.coords[coord].dof) = m.coordinate_value_from_geometry(j, fa, fb, m.q0);
    using K = Impl::Constraint::Kind;
    switch (j.type) {
      case JointSpec::Type::revolute:
        push({K::coincide, fa, fb, 0, 0, -1, 0, what});
        if (coord >= 0) {
          GMP_VERIFY(both_angles, what << ": a revolute coordinate needs two frames with an angle");
          push({K::angle, fa, fb, 0, 0, coord, 0, what});
        }
        break;
      case JointSpec::Type::weld:
        push({K::coincide, fa, fb, 0, 0, -1, 0, what});
        if (both_angles) push({K::angle, fa, fb, wrap(b.alpha - a.alpha), 0, -1, 0, what});
        break;
      case JointSpec::Type::prismatic:
        push({K::prismatic_perp, fa, fb, 0, j.axis, -1, 0, what});
        if (both_angles) push({K::angle, fa, fb, wrap(b.alpha - a.alpha), 0, -1, 0, what});
        if (coord >= 0) push({K::prismatic_axial, fa, fb, 0, j.axis, coord, 0, what});
        break;
      case JointSpec::Type::sliding: {
        GMP_VERIFY(m.frames[fb].kind == Impl::Frame::Kind::beam_sliding,
                   what << ": frame b of a sliding joint must be a beam");
        push({K::coincide, fa, fb, 0, 0, -1, 0, what});
        Impl::FrameValue bs;
        m.eval_frame(fb, m.q0, bs);
        push({K::angle, fa, fb, wrap(bs.alpha - a.alpha), 0, -1, 0, what});
        break;
      }
    }
  }
  // 5. Drives of the imposed coordinates.
  for (size_t ci = 0; ci < m.coords.size(); ++ci) {
    Impl::Coord& co = m.coords[ci];
    if (co.spec.drive != CoordinateSpec::Drive::imposed && !co.spec.servo) continue;
    const double theta0 = m.q0(co.dof);
    if (!co.spec.motion_has_initial) co.spec.motion.initial = theta0;
    const double start = co.spec.motion.value(0.0);
    if (std::abs(start - theta0) > 1e-9 * (1.0 + std::abs(theta0)))
      throw InputError(spec_.path + ": coordinates." + co.spec.name + ".motion: starts at " +
                       fmt(start) + ", but the geometry puts the coordinate at " + fmt(theta0) +
                       " at t = 0");
    if (co.spec.drive != CoordinateSpec::Drive::imposed) continue;
    co.drive_row = n_rows_;
    push({Impl::Constraint::Kind::drive, -1, -1, 0, 0, static_cast<int>(ci), 0,
          "the drive of " + co.spec.name});
  }
}

// ---- Model ---------------------------------------------------------------------------------

void Mechanism::mass(double, const Vector&, Sparse& M) const { M = impl_->M; }

void Mechanism::residual(double t, const Vector& q, const Vector& v, const Vector& a,
                         Vector& r) const {
  Vector Q;
  internal_force(q, r);
  applied_force(t, q, v, Q);
  r += impl_->M * a - Q;
}

void Mechanism::iteration_matrix(double t, const Vector& q, const Vector& v, const Vector&,
                                 double beta_p, double gamma_p, Sparse& S) const {
  Sparse K, Kq, Cv;
  stiffness(q, K);
  applied_force_tangent(t, q, v, Kq, Cv);
  S = beta_p * impl_->M + K;
  if (Kq.nonZeros() > 0) S += Kq;
  if (Cv.nonZeros() > 0) S += gamma_p * Cv;
}

double Mechanism::force_scale(double t, const Vector& q, const Vector& v, const Vector& a) const {
  Vector f, f_abs, Q;
  internal_force(q, f, &f_abs);
  applied_force(t, q, v, Q);
  return (impl_->M_abs * a.cwiseAbs() + f_abs + Q.cwiseAbs()).lpNorm<Eigen::Infinity>();
}

void Mechanism::internal_force(const Vector& q, Vector& f, Vector* abs_terms) const {
  f = Vector::Zero(n_dof_);
  if (abs_terms) *abs_terms = Vector::Zero(n_dof_);
  AncfBeam::Vec8 fe, ae;
  for (size_t i = 0; i < impl_->bodies.size(); ++i) {
    const Impl::Body& b = impl_->bodies[i];
    if (b.linear) {
      const int nl = b.linear->n_dof();
      f.segment(b.dof0, nl) = b.linear->stiffness() * q.segment(b.dof0, nl);
      if (abs_terms)
        abs_terms->segment(b.dof0, nl) = impl_->linear_K_abs[i] * q.segment(b.dof0, nl).cwiseAbs();
    }
    if (!b.beam) continue;
    for (int e = 0; e < b.beam->elements(); ++e) {
      const int d = b.dof0 + 4 * e;
      b.beam->element_force(q.segment<8>(d), fe, nullptr, abs_terms ? &ae : nullptr);
      f.segment<8>(d) += fe;
      if (abs_terms) abs_terms->segment<8>(d) += ae;
    }
  }
}

void Mechanism::stiffness(const Vector& q, Sparse& K) const {
  Triplets t;
  AncfBeam::Vec8 fe;
  AncfBeam::Mat8 Ke;
  for (const Impl::Body& b : impl_->bodies) {
    if (b.linear) {
      const Sparse& Kl = b.linear->stiffness();
      for (int k = 0; k < Kl.outerSize(); ++k)
        for (Sparse::InnerIterator it(Kl, k); it; ++it)
          t.emplace_back(b.dof0 + it.row(), b.dof0 + it.col(), it.value());
    }
    if (!b.beam) continue;
    for (int e = 0; e < b.beam->elements(); ++e) {
      const int d = b.dof0 + 4 * e;
      b.beam->element_force(q.segment<8>(d), fe, &Ke);
      for (int r = 0; r < 8; ++r)
        for (int c = 0; c < 8; ++c) t.emplace_back(d + r, d + c, Ke(r, c));
    }
  }
  K.resize(n_dof_, n_dof_);
  K.setFromTriplets(t.begin(), t.end());
}

void Mechanism::beam_matrices(const Vector& q, const Vector& dq, Sparse& A,
                              void (AncfBeam::*element)(const AncfBeam::Vec8&,
                                                        const AncfBeam::Vec8&, AncfBeam::Mat8&)
                                  const) const {
  Triplets t;
  AncfBeam::Mat8 Ke;
  for (const Impl::Body& b : impl_->bodies) {
    if (!b.beam) continue;
    for (int e = 0; e < b.beam->elements(); ++e) {
      const int d = b.dof0 + 4 * e;
      (b.beam.get()->*element)(q.segment<8>(d), dq.segment<8>(d), Ke);
      for (int r = 0; r < 8; ++r)
        for (int c = 0; c < 8; ++c) t.emplace_back(d + r, d + c, Ke(r, c));
    }
  }
  A.resize(n_dof_, n_dof_);
  A.setFromTriplets(t.begin(), t.end());
}

void Mechanism::stiffness_derivative(const Vector& q, const Vector& dq, Sparse& dK) const {
  // Only the ANCF beams' tangent depends on q (the linear beams' is constant, the other bodies
  // have no elastic forces).
  beam_matrices(q, dq, dK, &AncfBeam::element_stiffness_derivative);
}

void Mechanism::geometric_stiffness(const Vector& q, const Vector& dq, Sparse& Kg) const {
  // The linear beams have none (their strains are linear in q), the other bodies no elastic forces.
  beam_matrices(q, dq, Kg, &AncfBeam::element_geometric_stiffness);
}

double Mechanism::coordinate_force(const CoordinateSpec& c, double t, double th, double thd,
                                   double* k, double* d) {
  double r[3] = {0, 0, 0};
  if (c.servo) c.motion.evaluate(t, r);
  return c.force(th, thd, r[0], r[1], k, d);
}

const CoordinateSpec& Mechanism::coordinate(int i) const {
  GMP_VERIFY(i >= 0 && i < static_cast<int>(impl_->coords.size()), "no coordinate " << i);
  return impl_->coords[i].spec;
}

Scenario Mechanism::scenario() const {
  Scenario s;
  Vector q0, v0;
  initial_state(q0, v0);
  for (const Impl::Coord& co : impl_->coords) {
    Scenario::Coordinate c;
    c.name = co.spec.name;
    c.imposed = co.spec.drive == CoordinateSpec::Drive::imposed;
    c.has_motion = c.imposed || co.spec.servo;
    if (c.has_motion) c.motion = co.spec.motion;
    c.start = q0(co.dof), c.start_rate = v0(co.dof);
    s.coordinates.push_back(c);
  }
  for (const LoadSpec& l : spec_.loads) s.loads.push_back({l.name, l.history});
  s.t_end = spec_.integrator.t_end;
  s.step = spec_.integrator.step, s.rho_inf = spec_.integrator.rho_inf;
  return s;
}

void Mechanism::applied_force(double t, const Vector& q, const Vector& v, Vector& Q) const {
  Q = impl_->gravity_force;
  for (const Impl::Load& l : impl_->loads) impl_->add_load(l, q, l.spec.history.value(t), Q);
  std::vector<int> dofs;
  Vector Qs;
  for (const Impl::Spring& sp : impl_->springs) {
    impl_->eval_spring(sp, q, v, dofs, Qs, nullptr, nullptr);
    for (size_t i = 0; i < dofs.size(); ++i) Q(dofs[i]) += Qs(i);
  }
  double k, d;
  for (const Impl::Coord& c : impl_->coords)
    Q(c.dof) += coordinate_force(c.spec, t, q(c.dof), v(c.dof), &k, &d);
}

std::vector<LoadInfo> Mechanism::load_info() const {
  std::vector<LoadInfo> info;
  if (impl_->has_gravity) info.push_back({"gravity", true});
  for (const Impl::Load& l : impl_->loads) info.push_back({l.spec.name, false});
  return info;
}

void Mechanism::load_force(int k, const Vector& q, Vector& f) const {
  if (impl_->has_gravity && k == 0) {
    f = impl_->gravity_force;
    return;
  }
  const int l = k - (impl_->has_gravity ? 1 : 0);
  GMP_VERIFY(l >= 0 && l < static_cast<int>(impl_->loads.size()), "load_force: no load " << k);
  f = Vector::Zero(n_dof_);
  impl_->add_load(impl_->loads[l], q, 1.0, f);
}

void Mechanism::load_force_derivative(int k, const Vector& q, const Vector& dq, Vector& df) const {
  df = Vector::Zero(n_dof_);
  if (impl_->has_gravity && k == 0) return;  // constant
  const int l = k - (impl_->has_gravity ? 1 : 0);
  GMP_VERIFY(l >= 0 && l < static_cast<int>(impl_->loads.size()),
             "load_force_derivative: no load " << k);
  Impl::FrameValue f;
  const Eigen::MatrixXd H = impl_->load_tangent(impl_->loads[l], q, f);
  for (size_t i = 0; i < f.dofs.size(); ++i)
    for (size_t j = 0; j < f.dofs.size(); ++j) df(f.dofs[i]) += H(i, j) * dq(f.dofs[j]);
}

void Mechanism::applied_force_tangent(double t, const Vector& q, const Vector& v, Sparse& Kq,
                                      Sparse& Cv) const {
  Triplets tk, tc;
  Impl::FrameValue f;
  for (const Impl::Load& l : impl_->loads) {
    const Eigen::MatrixXd H = -l.spec.history.value(t) * impl_->load_tangent(l, q, f);
    for (size_t i = 0; i < f.dofs.size(); ++i)
      for (size_t j = 0; j < f.dofs.size(); ++j)
        if (H(i, j) != 0.0) tk.emplace_back(f.dofs[i], f.dofs[j], H(i, j));
  }
  std::vector<int> dofs;
  Vector Qs;
  Eigen::MatrixXd Ks, Cs;
  for (const Impl::Spring& sp : impl_->springs) {
    impl_->eval_spring(sp, q, v, dofs, Qs, &Ks, &Cs);
    for (size_t i = 0; i < dofs.size(); ++i)
      for (size_t j = 0; j < dofs.size(); ++j) {
        if (Ks(i, j) != 0.0) tk.emplace_back(dofs[i], dofs[j], Ks(i, j));
        if (Cs(i, j) != 0.0) tc.emplace_back(dofs[i], dofs[j], Cs(i, j));
      }
  }
  double k, d;
  for (const Impl::Coord& c : impl_->coords) {
    coordinate_force(c.spec, t, q(c.dof), v(c.dof), &k, &d);
    if (k != 0.0) tk.emplace_back(c.dof, c.dof, k);
    if (d != 0.0) tc.emplace_back(c.dof, c.dof, d);
  }
  Kq.resize(n_dof_, n_dof_);
  Kq.setFromTriplets(tk.begin(), tk.end());
  Cv.resize(n_dof_, n_dof_);
  Cv.setFromTriplets(tc.begin(), tc.end());
}

void Mechanism::constraints(double t, const Vector& q, Vector& phi) const {
  phi.resize(n_rows_);
  Impl::ConstraintValue cv;
  for (const Impl::Constraint& c : impl_->cons) {
    impl_->eval_constraint(c, t, q, false, cv);
    phi.segment(c.row, c.rows()) = cv.phi;
  }
}

void Mechanism::constraint_jacobian(double t, const Vector& q, Sparse& B) const {
  Triplets tr;
  Impl::ConstraintValue cv;
  for (const Impl::Constraint& c : impl_->cons) {
    impl_->eval_constraint(c, t, q, false, cv);
    for (int r = 0; r < c.rows(); ++r)
      for (size_t j = 0; j < cv.dofs.size(); ++j)
        if (cv.J(r, j) != 0.0) tr.emplace_back(c.row + r, cv.dofs[j], cv.J(r, j));
  }
  B.resize(n_rows_, n_dof_);
  B.setFromTriplets(tr.begin(), tr.end());
}

void Mechanism::add_constraint_hessian(double t, const Vector& q, const Vector& lambda,
                                       Sparse& S) const {
  Triplets tr;
  Impl::ConstraintValue cv;
  for (const Impl::Constraint& c : impl_->cons) {
    if (c.kind == Impl::Constraint::Kind::drive) continue;
    impl_->eval_constraint(c, t, q, true, cv);
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(cv.dofs.size(), cv.dofs.size());
    for (int r = 0; r < c.rows(); ++r) H += lambda(c.row + r) * cv.H[r];
    for (size_t i = 0; i < cv.dofs.size(); ++i)
      for (size_t j = 0; j < cv.dofs.size(); ++j)
        if (H(i, j) != 0.0) tr.emplace_back(cv.dofs[i], cv.dofs[j], H(i, j));
  }
  Sparse H(n_dof_, n_dof_);
  H.setFromTriplets(tr.begin(), tr.end());
  S += H;
}

void Mechanism::constraint_acceleration_terms(double t, const Vector& q, const Vector& v,
                                              Vector& c) const {
  c = Vector::Zero(n_rows_);
  Impl::ConstraintValue cv;
  for (const Impl::Constraint& k : impl_->cons) {
    if (k.kind == Impl::Constraint::Kind::drive) {
      double f[3];
      impl_->coords[k.coord].spec.motion.evaluate(t, f);
      c(k.row) = -f[2];
      continue;
    }
    impl_->eval_constraint(k, t, q, true, cv);
    Vector vl(cv.dofs.size());
    for (size_t i = 0; i < cv.dofs.size(); ++i) vl(i) = v(cv.dofs[i]);
    for (int r = 0; r < k.rows(); ++r) c(k.row + r) = vl.dot(cv.H[r] * vl);
  }
}

void Mechanism::constraint_rate(double t, const Vector&, Vector& phi_t) const {
  phi_t = Vector::Zero(n_rows_);
  for (const Impl::Constraint& k : impl_->cons)
    if (k.kind == Impl::Constraint::Kind::drive) {
      double f[3];
      impl_->coords[k.coord].spec.motion.evaluate(t, f);
      phi_t(k.row) = -f[1];
    }
}

std::vector<RigidCoordinate> Mechanism::rigid_coordinates() const {
  std::vector<RigidCoordinate> out;
  for (const Impl::Coord& c : impl_->coords)
    out.push_back({c.spec.name, c.dof, c.drive_row >= 0, c.drive_row, c.breaks});
  return out;
}

std::vector<std::string> Mechanism::output_names() const {
  std::vector<std::string> names;
  for (const OutputSpec& o : spec_.outputs) names.push_back(o.name);
  return names;
}

std::vector<OutputInfo> Mechanism::output_info() const {
  std::vector<OutputInfo> out;
  using K = OutputSpec::Kind;
  using D = OutputInfo::Depends;
  for (const Impl::Output& o : impl_->outputs) {
    OutputInfo info{o.spec.name, D::configuration, o.coord, "m"};
    const bool linear =
        o.coord >= 0 && impl_->coords[o.coord].joint >= 0 &&
        spec_.joints[impl_->coords[o.coord].joint].type != JointSpec::Type::revolute;
    switch (o.spec.kind) {
      case K::time:
        info.depends = D::time, info.units = "s";
        break;
      case K::coordinate:
        info.depends = D::coordinate, info.units = linear ? "m" : "rad";
        break;
      case K::coordinate_rate:
        info.depends = D::coordinate_rate, info.units = linear ? "m/s" : "rad/s";
        break;
      case K::drive_torque:
        info.depends = D::drive_torque, info.units = linear ? "N" : "N m";
        break;
      case K::energy:
        info.depends = D::energy, info.units = "J";
        break;
      default:
        break;
    }
    if (info.depends == D::configuration) info.coordinate = -1;
    out.push_back(info);
  }
  return out;
}

void Mechanism::outputs(double t, const Vector& q, const Vector& v, const Vector& lambda,
                        double* out) const {
  const Impl& m = *impl_;
  Impl::FrameValue p, f;
  for (size_t i = 0; i < m.outputs.size(); ++i) {
    const Impl::Output& o = m.outputs[i];
    double y = 0.0;
    using K = OutputSpec::Kind;
    switch (o.spec.kind) {
      case K::time:
        y = t;
        break;
      case K::coordinate:
        y = q(m.coords[o.coord].dof);
        break;
      case K::coordinate_rate:
        y = v(m.coords[o.coord].dof);
        break;
      case K::drive_torque: {
        const Impl::Coord& c = m.coords[o.coord];
        double k, d;
        y = c.drive_row >= 0 ? -lambda(c.drive_row)
                             : coordinate_force(c.spec, t, q(c.dof), v(c.dof), &k, &d);
        break;
      }
      case K::position:
      case K::displacement: {
        m.eval_frame(o.point, q, p);
        Vector2d r = p.p;
        if (o.frame >= 0 || o.rotor >= 0) {
          double angle;
          Vector2d origin;
          if (o.frame >= 0) {
            m.eval_frame(o.frame, q, f);
            angle = f.alpha, origin = f.p;
          } else {
            const Impl::Coord& c = m.coords[o.rotor];
            const Impl::Constraint* joint = nullptr;
            for (const Impl::Constraint& k : m.cons)
              if (k.coord == o.rotor && k.kind != Impl::Constraint::Kind::drive) joint = &k;
            m.eval_frame(joint->a, q, f);
            angle = f.alpha + q(c.dof), origin = f.p;
          }
          const Vector2d d = r - origin;
          r = Vector2d(std::cos(angle) * d.x() + std::sin(angle) * d.y(),
                       -std::sin(angle) * d.x() + std::cos(angle) * d.y());
        }
        y = r(o.spec.component) - o.reference;
        break;
      }
      case K::chord_deflection: {
        Impl::FrameValue a, b;
        m.eval_frame(o.point, q, p);
        m.eval_frame(o.from, q, a);
        m.eval_frame(o.to, q, b);
        const Vector2d chord = b.p - a.p, d = p.p - a.p;
        y = (chord.x() * d.y() - chord.y() * d.x()) / chord.norm() - o.reference;
        break;
      }
      case K::rigid_chain_deviation: {
        m.eval_frame(o.point, q, p);
        Vector2d r(o.spec.origin[0], o.spec.origin[1]);
        double angle = 0.0;
        for (size_t k = 0; k < o.chain.size(); ++k) {
          angle += q(m.coords[o.chain[k]].dof);
          r += o.spec.lengths[k] * unit(angle);
        }
        y = (p.p - r)(o.spec.component);
        break;
      }
      case K::energy:
        y = energy(q, v);
        break;
    }
    out[i] = y;
  }
}

double Mechanism::energy(const Vector& q, const Vector& v) const {
  const Impl& m = *impl_;
  double E = 0.5 * v.dot(m.M * v) - m.gravity_force.dot(q - m.q0);
  for (const Impl::Body& b : m.bodies) {
    if (b.linear) {
      const int nl = b.linear->n_dof();
      E += 0.5 * q.segment(b.dof0, nl).dot(b.linear->stiffness() * q.segment(b.dof0, nl));
    } else if (b.beam) {
      for (int e = 0; e < b.beam->elements(); ++e)
        E += b.beam->element_energy(q.segment<8>(b.dof0 + 4 * e));
    }
  }
  for (const Impl::Coord& c : m.coords)
    if (c.spec.spring) E += 0.5 * c.spec.stiffness * std::pow(q(c.dof) - c.spec.rest, 2);
  return E;
}

void Mechanism::initial_state(Vector& q0, Vector& v0) const {
  q0 = impl_->q0;
  v0 = impl_->v0;
}

namespace {
int pose_size(const BodySpec& b) {
  if (b.type == BodySpec::Type::beam) return b.formulation == BodySpec::Formulation::linear ? 1 : 3;
  return b.type == BodySpec::Type::rigid ? 3 : 2;
}
}  // namespace

int Mechanism::n_pose() const {
  int n = static_cast<int>(impl_->coords.size());
  for (const BodySpec& b : spec_.bodies) n += pose_size(b);
  return n;
}

void Mechanism::initial_pose(Vector& z) const {
  z.resize(n_pose());
  int k = 0;
  for (const BodySpec& b : spec_.bodies) {
    if (b.type == BodySpec::Type::beam && b.formulation == BodySpec::Formulation::linear) {
      z(k++) = 0.0;
    } else if (b.type == BodySpec::Type::beam) {
      z.segment<3>(k) << b.start[0], b.start[1], b.angle;
      k += 3;
    } else {
      z.segment<2>(k) << b.centre[0], b.centre[1];
      k += 2;
      if (b.type == BodySpec::Type::rigid) z(k++) = b.angle;
    }
  }
  for (const Impl::Coord& c : impl_->coords) z(k++) = impl_->q0(c.dof);
}

std::vector<int> Mechanism::coordinate_poses() const {
  std::vector<int> out;
  const int first = n_pose() - static_cast<int>(impl_->coords.size());
  for (size_t i = 0; i < impl_->coords.size(); ++i) out.push_back(first + static_cast<int>(i));
  return out;
}

void Mechanism::rigid_map(const Vector& z, Vector& q, Sparse* J) const {
  q = Vector::Zero(n_dof_);
  Triplets t;
  int k = 0;
  for (size_t i = 0; i < spec_.bodies.size(); ++i) {
    const BodySpec& b = spec_.bodies[i];
    const Impl::Body& body = impl_->bodies[i];
    if (body.linear) {
      q(body.u_dof()) = z(k);
      t.emplace_back(body.u_dof(), k, 1.0);
      k += 1;
    } else if (body.beam) {
      const Vector2d p = z.segment<2>(k), e = unit(z(k + 2)), n = perp(e);
      const double le = body.beam->element_length();
      for (int node = 0; node <= b.section.elements; ++node) {
        const int d = body.dof0 + 4 * node;
        q.segment<2>(d) = p + (node * le) * e;
        q.segment<2>(d + 2) = le * e;
        for (int r = 0; r < 2; ++r) {
          t.emplace_back(d + r, k + r, 1.0);
          t.emplace_back(d + r, k + 2, node * le * n(r));
          t.emplace_back(d + 2 + r, k + 2, le * n(r));
        }
      }
      k += 3;
    } else {
      const int m = body.ndof;  // rigid: (x, y, φ), point mass: (x, y)
      q.segment(body.dof0, m) = z.segment(k, m);
      for (int r = 0; r < m; ++r) t.emplace_back(body.dof0 + r, k + r, 1.0);
      k += m;
    }
  }
  for (const Impl::Coord& c : impl_->coords) {
    q(c.dof) = z(k);
    t.emplace_back(c.dof, k, 1.0);
    ++k;
  }
  if (J) {
    J->resize(n_dof_, n_pose());
    J->setFromTriplets(t.begin(), t.end());
  }
}

void Mechanism::transport(const Vector& z_from, const Vector& z_to, const Vector& dz_to,
                          const Eigen::MatrixXd& U, Eigen::MatrixXd& out,
                          Eigen::MatrixXd& dout) const {
  GMP_VERIFY(U.rows() == n_dof_ && z_from.size() == n_pose() && z_to.size() == n_pose() &&
                 dz_to.size() == n_pose(),
             "transport: fields of " << U.rows() << " rows for " << n_dof_
                                     << " DOFs, or poses of the wrong size");
  out = U;
  dout = Eigen::MatrixXd::Zero(U.rows(), U.cols());
  // Rows r, r + 1 (a planar vector) turned by the angle change at pose k, and the rate of it.
  auto turn = [&](int r, int k) {
    const double a = z_to(k) - z_from(k), c = std::cos(a), s = std::sin(a), da = dz_to(k);
    for (int j = 0; j < U.cols(); ++j) {
      const double x = U(r, j), y = U(r + 1, j);
      out(r, j) = c * x - s * y;
      out(r + 1, j) = s * x + c * y;
      dout(r, j) = -da * out(r + 1, j);  // d/da of R(a) u is the perpendicular of R(a) u
      dout(r + 1, j) = da * out(r, j);
    }
  };
  int k = 0;
  for (size_t i = 0; i < spec_.bodies.size(); ++i) {
    const Impl::Body& body = impl_->bodies[i];
    if (body.linear) {
      k += 1;
    } else if (body.beam) {
      for (int node = 0; node <= spec_.bodies[i].section.elements; ++node) {
        turn(body.dof0 + 4 * node, k + 2);
        turn(body.dof0 + 4 * node + 2, k + 2);
      }
      k += 3;
    } else {
      if (body.ndof == 3) turn(body.dof0, k + 2);  // a rigid body; a point mass (2) does not turn
      k += body.ndof;
    }
  }
}

void Mechanism::rigid_map_second(const Vector& z, const Vector& a, Vector& out) const {
  // Only a beam's angle enters nonlinearly: ∂²/∂α² of (p + s e(α), le e(α)) is −(s e, le e).
  out = Vector::Zero(n_dof_);
  int k = 0;
  for (size_t i = 0; i < spec_.bodies.size(); ++i) {
    const BodySpec& b = spec_.bodies[i];
    const Impl::Body& body = impl_->bodies[i];
    if (body.beam) {
      const Vector2d e = unit(z(k + 2));
      const double aa = a(k + 2) * a(k + 2), le = body.beam->element_length();
      for (int node = 0; node <= b.section.elements; ++node) {
        const int d = body.dof0 + 4 * node;
        out.segment<2>(d) = -aa * node * le * e;
        out.segment<2>(d + 2) = -aa * le * e;
      }
    }
    k += pose_size(b);
  }
}

double Mechanism::strain_energy(const Vector& q) const {
  double U = 0.0;
  for (const Impl::Body& b : impl_->bodies) {
    if (b.beam)
      for (int e = 0; e < b.beam->elements(); ++e)
        U += b.beam->element_energy(q.segment<8>(b.dof0 + 4 * e));
    if (b.linear) {
      const int nl = b.linear->n_dof();
      U += 0.5 * q.segment(b.dof0, nl).dot(b.linear->stiffness() * q.segment(b.dof0, nl));
    }
  }
  return U;
}

double Mechanism::kinetic_energy(const Vector& v) const { return 0.5 * v.dot(impl_->M * v); }

double Mechanism::gravity_potential(const Vector& q) const { return -impl_->gravity_force.dot(q); }

int Mechanism::coordinate_dof(const std::string& name) const {
  const auto it = impl_->coord_index.find(name);
  GMP_VERIFY(it != impl_->coord_index.end(), "unknown coordinate " << name);
  return impl_->coords[it->second].dof;
}

int Mechanism::body_dof(const std::string& name) const {
  const auto it = impl_->body_index.find(name);
  GMP_VERIFY(it != impl_->body_index.end(), "unknown body " << name);
  return impl_->bodies[it->second].dof0;
}

const AncfBeam& Mechanism::beam(const std::string& name) const {
  const auto it = impl_->body_index.find(name);
  GMP_VERIFY(it != impl_->body_index.end() && impl_->bodies[it->second].beam,
             name << " is not a beam");
  return *impl_->bodies[it->second].beam;
}

Eigen::Vector2d Mechanism::frame_position(const std::string& frame, const Vector& q) const {
  Impl::FrameValue v;
  impl_->eval_frame(impl_->make_frame(spec_, frame), q, v);
  return v.p;
}

}  // namespace gmp
