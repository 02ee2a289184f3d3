#pragma once
// The 25 perception primitives (report 001 Table 2.1, F1-F25) and the ZeroMQ topic each is
// published on, named like the seed's YARP output ports (§4.4, "/sensoryInterpretation/<f>:o").
// Where the seed gives two primitives one port (F11/F12 getHeadGaze, F13/F14 getObjects) the
// second gets a "2" so every primitive has its own topic; F24's port is trackHand (the seed's
// list repeats getHead there by mistake: Table 2.1 says trackHand).
#include <array>
#include <string>
#include <string_view>

namespace rigsense::rig {

struct PrimitiveTopic {
  int number;                 ///< F-number in Table 2.1
  std::string_view function;  ///< Table 2.1's name
  std::string_view topic;     ///< the ZeroMQ topic (the seed's port name)
};

inline constexpr std::array<PrimitiveTopic, 25> kPrimitiveTopics = {{
    {1, "checkMutualGaze", "/sensoryInterpretation/checkMutualGaze:o"},
    {2, "getArmAngle", "/sensoryInterpretation/getArmAngle:o"},
    {3, "getBody", "/sensoryInterpretation/getBody:o"},
    {4, "getBodyPose", "/sensoryInterpretation/getBodyPose:o"},
    {5, "getEyeGaze", "/sensoryInterpretation/getEyeGaze:o"},
    {6, "getEyes", "/sensoryInterpretation/getEyes:o"},
    {7, "getFaces", "/sensoryInterpretation/getFaces:o"},
    {8, "getGripLocation", "/sensoryInterpretation/getGripLocation:o"},
    {9, "getHands", "/sensoryInterpretation/getHands:o"},
    {10, "getHead", "/sensoryInterpretation/getHead:o"},
    {11, "getHeadGaze1", "/sensoryInterpretation/getHeadGaze:o"},
    {12, "getHeadGaze2", "/sensoryInterpretation/getHeadGaze2:o"},
    {13, "getObjects1", "/sensoryInterpretation/getObjects:o"},
    {14, "getObjects2", "/sensoryInterpretation/getObjects2:o"},
    {15, "getObjectTableDistance", "/sensoryInterpretation/getObjectTableDistance:o"},
    {16, "getSoundDirection", "/sensoryInterpretation/getSoundDirection:o"},
    {17, "identifyFace", "/sensoryInterpretation/identifyFace:o"},
    {18, "identifyFaceExpression", "/sensoryInterpretation/identifyFaceExpression:o"},
    {19, "identifyObject", "/sensoryInterpretation/identifyObject:o"},
    {20, "identifyTrajectory", "/sensoryInterpretation/identifyTrajectory:o"},
    {21, "identifyVoice", "/sensoryInterpretation/identifyVoice:o"},
    {22, "recognizeSpeech", "/sensoryInterpretation/recognizeSpeech:o"},
    {23, "trackFace", "/sensoryInterpretation/trackFace:o"},
    {24, "trackHand", "/sensoryInterpretation/trackHand:o"},
    {25, "trackObject", "/sensoryInterpretation/trackObject:o"},
}};

/// The topic of F`number` (1..25); throws InvalidArgument otherwise.
std::string primitive_topic(int number);

/// Topics a node publishes its sensor results on, and the fuser subscribes to.
inline std::string node_topic(const std::string& node, const std::string& what) {
  return "/rigsense/node/" + node + "/" + what;
}

}  // namespace rigsense::rig
