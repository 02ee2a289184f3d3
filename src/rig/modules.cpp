// The module registry: which names a config file may list, and what each wraps.
#include "rigsense/core/errors.hpp"
#include "rigsense/rig/module.hpp"

namespace rigsense::rig {

std::unique_ptr<Module> make_skeleton_module();
std::unique_ptr<Module> make_camera_selection_module();
std::unique_ptr<Module> make_gaze_module();
std::unique_ptr<Module> make_sound_module();
std::unique_ptr<Module> make_objects_module();
std::unique_ptr<Module> make_speech_module();
std::unique_ptr<Module> make_face_recognition_module();
std::unique_ptr<Module> make_voice_module();
std::unique_ptr<Module> make_body_pose_module();

std::vector<std::pair<std::string, std::string>> known_modules() {
  return {
      {"camera_selection",
       "the face front end on every camera (face detection + SDM landmarks, KLT + SDM tracking in between), "
       "the best-scoring camera selected with hysteresis, head pose on it: camID, F7 getFaces, F10 getHead, "
       "F12 getHeadGaze, F11 (head gaze on the table), F23 trackFace"},
      {"gaze",
       "on the selected camera: pupils by the improved IDO, eye angles (eq 3-4) composed with the head pose: "
       "F5 getEyeGaze, F6 getEyes, F1 checkMutualGaze (with the config's robot_head); after "
       "camera_selection"},
      {"skeleton",
       "Kinect skeletons to the world frame, fused across sensors (body kernels): F2 getArmAngle, F3 "
       "getBody, "
       "F4 getBodyPose, F9 getHands, F20 identifyTrajectory (waving), F24 trackHand"},
      {"body_pose",
       "skeletons from each Kinect's colour + registered depth by a pretrained pose network (BlazePose in "
       "OpenCV dnn, lifted with depth) for the skeleton module, where a Kinect has no tracker: every "
       "person; before skeleton"},
      {"sound",
       "the front Kinect's 4 microphones through streaming SRP-PHAT (audio kernels): F16 getSoundDirection, "
       "gated by the sound_level threshold"},
      {"speech",
       "keywords and short sentences of the config's speech_dictionary (pocketsphinx) in the front "
       "Kinect's audio, cut into utterances by the speech_level threshold, recognised off the frame "
       "thread: F22 recognizeSpeech"},
      {"voice",
       "who speaks each utterance of the front Kinect's audio (cut as speech cuts it), by the config's "
       "voice_model (one GMM per enrolled speaker over MFCCs), off the frame thread: F21 identifyVoice"},
      {"face_recognition",
       "on the selected camera's face: identity and expression by LBP + SVM (issue 7) with the config's "
       "identity_model and expression_model: F17 identifyFace, F18 identifyFaceExpression; after "
       "camera_selection"},
      {"objects",
       "the table Kinect's colour + depth through the table tracker (table and blob detection, labelled "
       "GM-PHD, "
       "depth lift, table plane): F8 getGripLocation, F13/F14 getObjects, F15 getObjectTableDistance, F19 "
       "identifyObject, F25 trackObject"},
  };
}

std::unique_ptr<Module> make_module(const std::string& name) {
  if (name == "camera_selection") return make_camera_selection_module();
  if (name == "gaze") return make_gaze_module();
  if (name == "skeleton") return make_skeleton_module();
  if (name == "sound") return make_sound_module();
  if (name == "objects") return make_objects_module();
  if (name == "speech") return make_speech_module();
  if (name == "face_recognition") return make_face_recognition_module();
  if (name == "voice") return make_voice_module();
  if (name == "body_pose") return make_body_pose_module();
  std::string known;
  for (const auto& [n, what] : known_modules()) known += (known.empty() ? "" : ", ") + n;
  throw InvalidArgument("modules: unknown module '" + name + "' (known: " + known + ")");
}

}  // namespace rigsense::rig
