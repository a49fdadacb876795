#include "clearbag/calib/hand_eye.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <sstream>

#include "clearbag/core/errors.hpp"

namespace clearbag::calib {
namespace {

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

// X with a small change of its 6 parameters (dp [m], dw [rad], both in the frame's parent).
Eigen::Isometry3d perturbed(const Eigen::Isometry3d& X, const Eigen::Matrix<double, 6, 1>& d) {
  Eigen::Isometry3d Y = X;
  Y.translation() += d.head<3>();
  Y.linear() = exp_so3(d.tail<3>()) * X.linear();
  return Y;
}

cv::Mat camera_matrix(const PinholeIntrinsics& K) {
  return (cv::Mat_<double>(3, 3) << K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
}
cv::Mat distortion_coeffs(const PinholeIntrinsics& K) {
  cv::Mat D(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) D.at<double>(i) = K.distortion[i];
  return D;
}

struct View {
  const HandEyeSample* sample;
  Eigen::Isometry3d X_CB;
};

// Reprojection residuals of every corner of every view at (X_CW, X_EB), stacked (u, v) pairs.
Eigen::VectorXd residuals(const PinholeIntrinsics& K, const std::vector<View>& views,
                          const Eigen::Isometry3d& X_CW, const Eigen::Isometry3d& X_EB) {
  std::size_t n = 0;
  for (const View& v : views) n += v.sample->board.p_B.size();
  Eigen::VectorXd r(2 * n);
  std::size_t k = 0;
  for (const View& v : views) {
    const Eigen::Isometry3d X_CB = X_CW * v.sample->X_WE * X_EB;
    const auto& obs = v.sample->board;
    for (std::size_t j = 0; j < obs.p_B.size(); ++j, ++k) {
      const Eigen::Vector3d p_C = X_CB * obs.p_B[j];
      // Behind the camera: a large but finite residual keeps the solver away.
      const Eigen::Vector2d uv = p_C.z() > 1e-6 ? K.project_normalised(p_C.head<2>() / p_C.z())
                                                : Eigen::Vector2d(1e6, 1e6);
      r.segment<2>(2 * k) = uv - obs.uv_px[j];
    }
  }
  return r;
}

double rms(const Eigen::VectorXd& r) {
  return r.size() ? std::sqrt(r.squaredNorm() / (r.size() / 2)) : 0.0;
}

// Levenberg-Marquardt over (X_CW, X_EB) with a forward-difference Jacobian (12 columns).
int refine(const PinholeIntrinsics& K, const std::vector<View>& views, Eigen::Isometry3d& X_CW,
           Eigen::Isometry3d& X_EB, int max_iterations) {
  using Vec12 = Eigen::Matrix<double, 12, 1>;
  auto apply = [](const Eigen::Isometry3d& A, const Eigen::Isometry3d& B, const Vec12& d,
                  Eigen::Isometry3d& A2, Eigen::Isometry3d& B2) {
    A2 = perturbed(A, d.head<6>());
    B2 = perturbed(B, d.tail<6>());
  };
  Eigen::VectorXd r = residuals(K, views, X_CW, X_EB);
  double cost = r.squaredNorm(), lambda = 1e-3;
  int it = 0;
  for (; it < max_iterations; ++it) {
    Eigen::MatrixXd J(r.size(), 12);
    for (int c = 0; c < 12; ++c) {
      const double h = 1e-7;  // [m] or [rad]
      Vec12 d = Vec12::Zero();
      d[c] = h;
      Eigen::Isometry3d A, B;
      apply(X_CW, X_EB, d, A, B);
      J.col(c) = (residuals(K, views, A, B) - r) / h;
    }
    const Eigen::Matrix<double, 12, 12> JtJ = J.transpose() * J;
    const Vec12 g = J.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < 10 && !improved; ++tries) {
      Eigen::Matrix<double, 12, 12> H = JtJ;
      H.diagonal() += lambda * JtJ.diagonal().cwiseMax(1e-9);
      const Vec12 d = -H.ldlt().solve(g);
      Eigen::Isometry3d A, B;
      apply(X_CW, X_EB, d, A, B);
      const Eigen::VectorXd r2 = residuals(K, views, A, B);
      if (r2.squaredNorm() < cost) {
        const double gain = cost - r2.squaredNorm();
        X_CW = A;
        X_EB = B;
        r = r2;
        cost = r2.squaredNorm();
        lambda = std::max(lambda / 10, 1e-12);
        improved = true;
        if (gain < 1e-12 * (1 + cost) && d.norm() < 1e-12) return it + 1;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) break;  // at the minimum: no step lowers the cost any more
  }
  return it;
}

bool closed_form(const std::vector<View>& views, Eigen::Isometry3d& X_CW, Eigen::Isometry3d& X_EB) {
  std::vector<cv::Mat> R_CB, t_CB, R_WE, t_WE;
  for (const View& v : views) {
    cv::Mat R, t, R2, t2;
    cv::eigen2cv(Eigen::Matrix3d(v.X_CB.linear()), R);
    cv::eigen2cv(Eigen::Vector3d(v.X_CB.translation()), t);
    cv::eigen2cv(Eigen::Matrix3d(v.sample->X_WE.linear()), R2);
    cv::eigen2cv(Eigen::Vector3d(v.sample->X_WE.translation()), t2);
    R_CB.push_back(R);
    t_CB.push_back(t);
    R_WE.push_back(R2);
    t_WE.push_back(t2);
  }
  // OpenCV's c_T_w w_T_b = c_T_g g_T_b with its world = our board B, its base = our E and its
  // gripper = our robot base W: X_CB X_BE = X_CW X_WE.
  cv::Mat R_BE, t_BE, R_CW, t_CW;
  try {
    cv::calibrateRobotWorldHandEye(R_CB, t_CB, R_WE, t_WE, R_BE, t_BE, R_CW, t_CW,
                                   cv::CALIB_ROBOT_WORLD_HAND_EYE_SHAH);
  } catch (const cv::Exception&) {
    return false;
  }
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  cv::cv2eigen(R_CW, R);
  cv::cv2eigen(t_CW, t);
  X_CW.linear() = R;
  X_CW.translation() = t;
  cv::cv2eigen(R_BE, R);
  cv::cv2eigen(t_BE, t);
  Eigen::Isometry3d X_BE = Eigen::Isometry3d::Identity();
  X_BE.linear() = R;
  X_BE.translation() = t;
  X_EB = X_BE.inverse();
  return X_CW.matrix().allFinite() && X_EB.matrix().allFinite();
}

}  // namespace

void HandEyeOptions::validate() const {
  if (min_corners < 4) throw ConfigError("HandEyeOptions.min_corners must be >= 4");
  if (max_iterations < 0) throw ConfigError("HandEyeOptions.max_iterations must be >= 0");
  if (!(outlier_rms_px > 0)) throw ConfigError("HandEyeOptions.outlier_rms_px must be > 0 px");
}

const char* to_string(HandEyeStatus s) {
  switch (s) {
    case HandEyeStatus::kOk:
      return "ok";
    case HandEyeStatus::kTooFewViews:
      return "too_few_views";
    case HandEyeStatus::kDegenerate:
      return "degenerate";
  }
  return "?";
}

double rotation_distance_rad(const Eigen::Isometry3d& X_a, const Eigen::Isometry3d& X_b) {
  return Eigen::AngleAxisd(X_a.linear().transpose() * X_b.linear()).angle();
}
double position_distance_m(const Eigen::Isometry3d& X_a, const Eigen::Isometry3d& X_b) {
  return (X_a.translation() - X_b.translation()).norm();
}

bool board_pose_in_camera(const PinholeIntrinsics& K, const BoardObservation& obs,
                          Eigen::Isometry3d& X_CB) {
  if (obs.p_B.size() < 4 || obs.p_B.size() != obs.uv_px.size()) return false;
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (std::size_t i = 0; i < obs.p_B.size(); ++i) {
    object.emplace_back(obs.p_B[i].x(), obs.p_B[i].y(), obs.p_B[i].z());
    image.emplace_back(obs.uv_px[i].x(), obs.uv_px[i].y());
  }
  cv::Mat rvec, tvec;
  bool ok = false;
  try {
    // Planar board: IPPE gives the global solution, the iterative solver polishes it.
    ok = cv::solvePnP(object, image, camera_matrix(K), distortion_coeffs(K), rvec, tvec, false,
                      cv::SOLVEPNP_IPPE);
    if (ok)
      ok = cv::solvePnP(object, image, camera_matrix(K), distortion_coeffs(K), rvec, tvec, true,
                        cv::SOLVEPNP_ITERATIVE);
  } catch (const cv::Exception&) {
    return false;
  }
  if (!ok) return false;
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Eigen::Matrix3d R_e;
  Eigen::Vector3d t_e;
  cv::cv2eigen(R, R_e);
  cv::cv2eigen(tvec, t_e);
  X_CB = Eigen::Isometry3d::Identity();
  X_CB.linear() = R_e;
  X_CB.translation() = t_e;
  return X_CB.matrix().allFinite();
}

HandEyeResult solve_eye_to_hand(const PinholeIntrinsics& K,
                                const std::vector<HandEyeSample>& samples,
                                const HandEyeOptions& options) {
  K.validate();
  options.validate();
  HandEyeResult res;
  std::vector<View> views;
  res.views.resize(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const HandEyeSample& s = samples[i];
    if (!s.X_WE.matrix().allFinite())
      throw InputError("hand-eye sample '" + s.name + "': X_WE is not finite");
    if (s.board.p_B.size() != s.board.uv_px.size())
      throw InputError("hand-eye sample '" + s.name + "': corner and pixel counts differ");
    for (std::size_t j = 0; j < s.board.p_B.size(); ++j)
      if (!s.board.p_B[j].allFinite() || !s.board.uv_px[j].allFinite())
        throw InputError("hand-eye sample '" + s.name + "': a corner is not finite");
    res.views[i].name = s.name;
    res.views[i].corners = static_cast<int>(s.board.p_B.size());
    Eigen::Isometry3d X_CB;
    if (res.views[i].corners >= options.min_corners && board_pose_in_camera(K, s.board, X_CB))
      views.push_back({&s, X_CB});
  }
  auto fail = [&](HandEyeStatus st, const std::string& why) {
    res.status = st;
    res.message = why;
    res.views_used = static_cast<int>(views.size());
    return res;
  };
  if (views.size() < 3)
    return fail(HandEyeStatus::kTooFewViews,
                std::to_string(views.size()) + " views with at least " +
                    std::to_string(options.min_corners) + " corners; 3 or more are needed");
  // Rotations about at least two axes: otherwise the rotation about the common axis is
  // unobservable.
  Eigen::Vector3d axis0 = Eigen::Vector3d::Zero();
  bool two_axes = false;
  for (std::size_t i = 1; i < views.size() && !two_axes; ++i) {
    const Eigen::AngleAxisd a(views[0].sample->X_WE.linear().transpose() *
                              views[i].sample->X_WE.linear());
    if (a.angle() < 0.05) continue;
    if (axis0.isZero())
      axis0 = a.axis();
    else if (axis0.cross(a.axis()).norm() > 0.1)
      two_axes = true;
  }
  if (!two_axes)
    return fail(
        HandEyeStatus::kDegenerate,
        "the arm poses turn the board about fewer than two different axes (by more than 3 deg)");

  Eigen::Isometry3d X_CW = Eigen::Isometry3d::Identity(), X_EB = Eigen::Isometry3d::Identity();
  auto solve = [&]() {
    if (!closed_form(views, X_CW, X_EB)) return false;
    res.X_WC_closed_form = X_CW.inverse();
    if (options.refine_reprojection)
      res.iterations += refine(K, views, X_CW, X_EB, options.max_iterations);
    return true;
  };
  if (!solve()) return fail(HandEyeStatus::kDegenerate, "the closed-form solver failed");
  // Outliers (a misdetection, a pose entry that does not belong to its image): while the worst
  // view's RMS exceeds outlier_rms_px, leave it out and solve again, at most a third of the views.
  const std::size_t max_removed = views.size() / 3;
  for (std::size_t removed = 0; removed < max_removed && views.size() > 3; ++removed) {
    std::size_t worst = 0;
    double worst_rms = -1.0;
    for (std::size_t i = 0; i < views.size(); ++i) {
      const double e = rms(residuals(K, {views[i]}, X_CW, X_EB));
      if (e > worst_rms) {
        worst_rms = e;
        worst = i;
      }
    }
    if (worst_rms <= options.outlier_rms_px) break;
    views.erase(views.begin() + static_cast<std::ptrdiff_t>(worst));
    if (!solve()) return fail(HandEyeStatus::kDegenerate, "the closed-form solver failed");
  }
  res.X_WC = X_CW.inverse();
  res.X_EB = X_EB;
  res.views_used = static_cast<int>(views.size());
  res.reprojection_rms_px = rms(residuals(K, views, X_CW, X_EB));
  for (std::size_t i = 0; i < samples.size(); ++i) {
    HandEyeViewResidual& out = res.views[i];
    for (const View& v : views) out.used |= v.sample == &samples[i];
    Eigen::Isometry3d X_CB;
    if (out.corners < 4 || !board_pose_in_camera(K, samples[i].board, X_CB)) continue;
    const View v{&samples[i], X_CB};
    out.reprojection_rms_px = rms(residuals(K, {v}, X_CW, X_EB));
    const Eigen::Isometry3d X_WC_i = samples[i].X_WE * X_EB * X_CB.inverse();
    out.position_error_m = position_distance_m(X_WC_i, res.X_WC);
    out.rotation_error_rad = rotation_distance_rad(X_WC_i, res.X_WC);
  }
  res.status = HandEyeStatus::kOk;
  return res;
}

}  // namespace clearbag::calib
