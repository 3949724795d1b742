// The FMU's engines (fmu_engine.hpp): one template over the arm type.
#include "fmu_engine.hpp"

#include "flexlink/simulate/rk4.hpp"

namespace flexlink::fmu {

namespace {

template <class ArmT>
class ArmEngine final : public Engine {
 public:
  using Vector = typename ArmT::Vector;
  using JointVector = typename ArmT::JointVector;

  ArmEngine(const ArmParameters& p, std::string name)
      : arm_(p),
        name_(std::move(name)),
        data_(arm_),
        rk4_(arm_),
        q_(Vector::Zero(arm_.coordinates())),
        qd_(Vector::Zero(arm_.coordinates())),
        u_(JointVector::Zero(arm_.links())) {}

  std::string name() const override { return name_; }

  // flatten: the whole evaluation inlined into this one call, as a caller's loop over the
  // fixed-size type gets it (measured: ./scripts/bench --fmu)
  __attribute__((flatten)) bool accelerations(const double* q, const double* qd, const double* u,
                                              double* qdd) noexcept override {
    const int N = arm_.coordinates();
    const bool ok = forwardDynamics(arm_, data_, Eigen::Map<const Vector>(q, N),
                                    Eigen::Map<const Vector>(qd, N),
                                    Eigen::Map<const JointVector>(u, arm_.links()));
    Eigen::Map<Vector>(qdd, N) = data_.qdd;
    return ok;
  }

  bool rk4(double t, double dt, long steps, const Eigen::VectorXd& u, Eigen::VectorXd& q,
           Eigen::VectorXd& qd) noexcept override {
    q_ = q;
    qd_ = qd;
    u_ = u;
    const auto input = [this](double, const auto&, const auto&) -> const JointVector& {
      return u_;
    };
    bool ok = true;
    for (long k = 0; k < steps && ok; ++k, t += dt)
      ok = rk4Step(arm_, rk4_, input, t, dt, q_, qd_) && q_.allFinite() && qd_.allFinite();
    q = q_;
    qd = qd_;
    return ok;
  }

  void startCvode(const CvodeOptions& options, double t, const Eigen::VectorXd& q,
                  const Eigen::VectorXd& qd) override {
    cvode_.reset();
    cvode_ = std::make_unique<CvodeStepper<ArmT>>(arm_, options, q, qd, t);
  }

  void cvodeStep(const Eigen::VectorXd& u, double h, Eigen::VectorXd& q,
                 Eigen::VectorXd& qd) override {
    if (!cvode_) throw Error("CVODE was not started");
    u_ = u;
    cvode_->setInput(u_);
    try {
      cvode_->step(h);
    } catch (...) {
      q = cvode_->q();
      qd = cvode_->qd();
      throw;
    }
    q = cvode_->q();
    qd = cvode_->qd();
  }

 private:
  ArmT arm_;
  std::string name_;
  ArmData<ArmT> data_;
  Rk4Data<ArmT> rk4_;
  Vector q_, qd_;
  JointVector u_;
  std::unique_ptr<CvodeStepper<ArmT>> cvode_;
};

template <int Links, int Modes>
std::unique_ptr<Engine> fixed(const ArmParameters& p) {
  if (static_cast<int>(p.links.size()) != Links) return nullptr;
  for (const auto& l : p.links)
    if (l.modes != Modes) return nullptr;
  return std::make_unique<ArmEngine<Arm<Links, Modes>>>(
      p, "Arm<" + std::to_string(Links) + ", " + std::to_string(Modes) + ">");
}

}  // namespace

std::unique_ptr<Engine> makeEngine(const ArmParameters& p) {
  if (!p.links.empty() && p.links.front().joint)
    return std::make_unique<ArmEngine<ElasticJointArm<DynamicArm>>>(p,
                                                                    "ElasticJointArm<DynamicArm>");
  if (auto e = fixed<2, 2>(p)) return e;
  if (auto e = fixed<1, 3>(p)) return e;
  return std::make_unique<ArmEngine<DynamicArm>>(p, "DynamicArm");
}

}  // namespace flexlink::fmu
