#pragma once
// Options of the waving detector (wave.hpp; docs/body.md, "Waving"). The first four are the
// zig-zag of the original detector (tuned on UTKinect); the others are the gates that keep it
// from firing on other arm motions (issue 26 part 4). Each gate has a value that switches it off
// (named below), so `WaveOptions::zigzag_only()` is the original detector.
#include <Eigen/Core>
#include <cmath>
#include <limits>

#include "rigsense/body/features.hpp"
#include "rigsense/core/errors.hpp"

namespace rigsense::body {

struct WaveOptions {
  double amplitude_m = 0.30;      ///< smallest reversal that ends a leg
  int min_legs = 3;               ///< consecutive strokes that make a wave (3 = one and a half cycles)
  double max_leg_s = 1.5;         ///< a slower leg is not a stroke (lowest frequency 1 / (2 max_leg_s))
  double raised_margin_m = 0.15;  ///< the hand must rise this far above its shoulder in each stroke
  Eigen::Vector3d up = default_up();
  /// A faster leg is not a stroke (highest frequency 1 / (2 min_leg_s)): jumps of a joint and
  /// scratching are quicker than any wave. 0: off.
  double min_leg_s = 0.15;
  /// Forearm strokes: a second zig-zag on the lateral axis with this smaller reversal, for a
  /// forearm swinging about the elbow (a child's wave moves the hand 0.2 m, not UTKinect's 0.6 m).
  /// Its legs need no raised hand but the two tests below. 0: off.
  double forearm_amplitude_m = 0.22;
  /// Forearm strokes: the hand rises to within this of its shoulder's height somewhere in the leg
  /// (a wave at shoulder height counts, wiping a table at the waist does not).
  double forearm_raised_margin_m = -0.15;
  /// Forearm strokes: the hand above its elbow by this much in at least half of the frames (the
  /// thesis's "hand above the elbow").
  double elbow_margin_m = -0.05;
  /// Forearm strokes: the hand's vertical range over the leg at most this times its lateral
  /// reversal (a forearm pendulum of +-40 degrees: 0.2; drawing a circle 0.5, an x 1).
  double max_cross_ratio = 0.25;
  /// Every stroke: the range of the hand's depth (body frame z: punching, hammering, throwing)
  /// over the leg at most this times its reversal; a wave swings in the frontal plane. inf: off.
  double max_depth_ratio = std::numeric_limits<double>::infinity();
  /// A lateral leg that ends with the two hands closer than this is a clap, not a stroke. 0: off.
  double clap_distance_m = 0.15;
  /// Whether vertical legs count as strokes (UTKinect's waves sweep the arms over the head and
  /// down); false: only side-to-side strokes.
  bool vertical_strokes = false;

  /// The original detector (before issue 26 part 4): the two zig-zags of amplitude_m alone, every
  /// gate off, max_leg_s 1.2 s. The defaults were chosen on generated subjects and UTKinect
  /// subjects 1-5 (scripts/eval-waving).
  static WaveOptions zigzag_only() {
    WaveOptions o;
    o.max_leg_s = 1.2;
    o.min_leg_s = 0.0;
    o.forearm_amplitude_m = 0.0;
    o.max_depth_ratio = std::numeric_limits<double>::infinity();
    o.clap_distance_m = 0.0;
    o.vertical_strokes = true;
    return o;
  }

  void check() const {
    require(std::isfinite(amplitude_m) && amplitude_m > 0, "amplitude_m", "must be > 0, got ", amplitude_m);
    require(min_legs >= 1, "min_legs", "must be >= 1, got ", min_legs);
    require(std::isfinite(max_leg_s) && max_leg_s > 0, "max_leg_s", "must be > 0, got ", max_leg_s);
    require(std::isfinite(raised_margin_m), "raised_margin_m", "must be finite, got ", raised_margin_m);
    require(up.allFinite() && up.norm() > 1e-9, "up", "must be a finite non-zero vector");
    require(std::isfinite(min_leg_s) && min_leg_s >= 0 && min_leg_s < max_leg_s, "min_leg_s",
            "must be >= 0 and < max_leg_s, got ", min_leg_s);
    require(std::isfinite(forearm_amplitude_m) && forearm_amplitude_m >= 0, "forearm_amplitude_m",
            "must be >= 0 (0: off), got ", forearm_amplitude_m);
    require(std::isfinite(forearm_raised_margin_m), "forearm_raised_margin_m", "must be finite, got ",
            forearm_raised_margin_m);
    require(std::isfinite(elbow_margin_m), "elbow_margin_m", "must be finite, got ", elbow_margin_m);
    require(!std::isnan(max_cross_ratio) && max_cross_ratio > 0, "max_cross_ratio", "must be > 0, got ",
            max_cross_ratio);
    require(!std::isnan(max_depth_ratio) && max_depth_ratio > 0, "max_depth_ratio",
            "must be > 0 (inf: off), got ", max_depth_ratio);
    require(std::isfinite(clap_distance_m) && clap_distance_m >= 0, "clap_distance_m", "must be >= 0, got ",
            clap_distance_m);
  }
};

}  // namespace rigsense::body
