#pragma once
// A generic 3-D face model for head pose (report 001 §3.1: POSIT on facial landmarks and a 3-D
// face model), for 11 FG-NET landmarks that a frontal or half-profile face keeps visible.
//
// Where the numbers come from: x, y are the medians (symmetrised) of the 616 FG-NET shapes of
// subjects 001-050 (the landmark training split), each rotated so the pupils are level, centred
// between the pupils and scaled to a 63 mm pupil distance (the adult mean inter-pupillary
// distance). FG-NET has no depth: z is the depth of each point behind the nose tip in the generic
// 6-point head model popularised by S. Mallick ("Head Pose Estimation using OpenCV and Dlib",
// learnopencv.com, 2016: eye corners 27 mm, mouth corners 25 mm, chin 13 mm behind the nose tip,
// at about 0.2 mm per model unit), with the pupils, inner corners and subnasale interpolated.
// It is an average face: expect a few degrees of model error on any one real person.
//
// Head frame: origin between the pupils, x towards the image's right when the face looks
// straight into the camera, y down (towards the chin), z into the head (away from a camera
// that faces it). A frontal face in front of a camera has cam_from_head rotation = I.
#include <Eigen/Core>

#include <array>
#include <vector>

#include "rigsense/face/landmarks.hpp"

namespace rigsense::face {

struct FaceModel3D {
  std::vector<int> landmark_indices;  ///< which FG-NET landmark each model point is
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> points_in_head_m;  ///< metres, head frame

  int size() const { return int(landmark_indices.size()); }

  /// The generic model described above (metres).
  static FaceModel3D fgnet_generic() {
    struct Entry {
      int index;
      double x_mm, y_mm, z_mm;
    };
    static constexpr std::array<Entry, 11> entries{{
        {fgnet::pupil_a, -31.5, 0.0, 0.0},
        {fgnet::pupil_b, 31.5, 0.0, 0.0},
        {fgnet::outer_corner_a, -44.2, 2.1, 7.0},
        {fgnet::inner_corner_a, -18.6, 2.8, 2.0},
        {fgnet::outer_corner_b, 44.2, 2.1, 7.0},
        {fgnet::inner_corner_b, 18.6, 2.8, 2.0},
        {fgnet::nose_tip, 0.0, 38.8, -20.0},
        {fgnet::subnasale, 0.0, 48.6, -8.0},
        {fgnet::mouth_corner_a, -25.0, 64.8, 5.0},
        {fgnet::mouth_corner_b, 25.0, 64.8, 5.0},
        {fgnet::chin, 0.0, 108.8, -7.0},
    }};
    FaceModel3D model;
    model.points_in_head_m.resize(int(entries.size()), 3);
    for (size_t i = 0; i < entries.size(); ++i) {
      model.landmark_indices.push_back(entries[i].index);
      model.points_in_head_m.row(int(i)) << entries[i].x_mm * 1e-3, entries[i].y_mm * 1e-3,
          entries[i].z_mm * 1e-3;
    }
    return model;
  }
};

}  // namespace rigsense::face
