// Vision pose source of CUBE^2 (its paper, Sec. 6; docs/vision.md): a synthetic camera that
// renders the end-effector with its marker, the detection of the red square (HSV segmentation,
// contours, centroid) or an ArUco marker, the paper's triangle-similarity method (8)-(11) and the
// full 6-DOF pose by solvePnP (IPPE for a square), with a confidence and a clear "not found".
// The calls are offline (they allocate); a camera thread runs them at its own frame rate and
// feeds SensorReadings::external_pose. OpenCV stays in the sources.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "cablekit/device/camera.hpp"
#include "cablekit/model/robot_model.hpp"
#include "cablekit/types.hpp"

namespace cablekit {

/// A marker on the end-effector.
struct MarkerSpec {
  enum class Kind { RedSquare, Aruco };
  Kind kind = Kind::RedSquare;
  double size = 0.070;  ///< Side (m): the red square's, or the ArUco's outer black border.
  std::string dictionary = "DICT_4X4_50";  ///< ArUco dictionary (OpenCV's predefined names).
  int id = 0;                              ///< ArUco marker id.
  /// The marker's frame (x, y in its plane, z out of its face; origin at its centre) to the
  /// platform's frame.
  RigidTransform marker_to_platform;
};
/// Parses --marker "red-square" or "aruco:DICT:ID" (DICT as OpenCV names it, "DICT_" optional,
/// any case: aruco:4x4_50:7); size in m. Throws naming `option` and the valid forms.
MarkerSpec parseMarker(const std::string& text, double size,
                       const std::string& option = "--marker");
/// Names of OpenCV's predefined ArUco dictionaries ("DICT_4X4_50", ...).
std::vector<std::string> arucoDictionaryNames();
/// "red-square" or "aruco:DICT_4X4_50:7".
std::string toString(const MarkerSpec& m);
/// Where a robot carries its marker: centred on the platform's top face (the highest platform
/// attachment's z; CUBE^2: the upper triangle at d = 148 mm), facing up (+z of the platform).
RigidTransform defaultMarkerMount(const RobotModel& robot);

/// A red object in view that is not the marker (image coordinates).
struct Distractor {
  enum class Shape { Disc, Rectangle };
  Shape shape = Shape::Disc;
  Vec2 centre = Vec2(100, 100);  ///< px.
  Vec2 size = Vec2(40, 40);      ///< Width and height (px); a disc's diameter is size.x().
  double angle = 0.0;            ///< Rotation (rad).
  std::array<double, 3> bgr = {40, 30, 200};  ///< Colour (0-255, before the light gain).
};

/// What the synthetic camera sees besides the pose.
struct RenderOptions {
  double light = 1.0;         ///< Gain on every colour (dim < 1 < bright), saturating at 255.
  double noise = 0.0;         ///< Gaussian sensor noise, standard deviation (grey levels).
  double blur = 0.0;          ///< Gaussian blur (defocus), standard deviation (px).
  double motion_blur = 0.0;   ///< Linear motion blur, length (px).
  double motion_angle = 0.0;  ///< Its direction in the image (rad).
  /// Occlusion by the patient's hand: a skin-coloured rectangle (x, y, width, height in px);
  /// width or height <= 0: none.
  std::array<double, 4> occlusion = {0, 0, 0, 0};
  std::vector<Distractor> distractors;  ///< Red objects in view.
  bool frame = true;                    ///< Draw the robot's frame (bars between the cable exits).
  bool cables = true;                   ///< Draw the cables.
  bool platform = true;         ///< Draw the end-effector's body and the plate under the marker.
  unsigned long long seed = 1;  ///< Noise seed.
};

/// Exact image of a marker as rendered: the ground truth of the tests.
struct RenderTruth {
  std::array<Vec2, 4> corners;  ///< Marker corners (px) in MarkerDetection order.
  Vec2 centre;                  ///< Image of the marker's centre (px).
  RigidTransform marker_to_camera;
  RigidTransform platform_to_frame;
  bool in_view = false;  ///< All four corners inside the image, the marker facing the camera.
};

/// Renders what the camera sees of the robot at pose x carrying `markers` (usually one).
/// Polygons are filled with their exact pixel coverage (an analytic area rasteriser; edges
/// subdivided so that lens distortion bends them), so corners and centroids of the picture are
/// known to well below a hundredth of a pixel. truth, when given, receives markers[0]'s.
Image renderScene(const RobotModel& robot, const Pose& x, const CameraModel& camera,
                  const std::vector<MarkerSpec>& markers, const RenderOptions& options = {},
                  RenderTruth* truth = nullptr);
/// Renders a white-bordered chessboard at board_to_camera (m), for calibration tests.
Image renderChessboard(const CameraModel& camera, const ChessboardSpec& board,
                       const RigidTransform& board_to_camera, const RenderOptions& options = {});

/// Board poses for a calibration set: `views` poses (seeded), at 1.5 to 2.3 times the distance
/// where the board would fill the image's width, tilted up to 29 deg, turned up to 17 deg.
std::vector<RigidTransform> calibrationBoardPoses(const CameraModel& camera,
                                                  const ChessboardSpec& board, int views,
                                                  unsigned long long seed = 1);

/// Thresholds of the marker detector.
struct DetectorOptions {
  /// HSV segmentation of red (OpenCV's H in 0-180): |H - 0| <= hue_tolerance (wrapping),
  /// S >= min_saturation, V >= min_value (0-255).
  double hue_tolerance = 12, min_saturation = 110, min_value = 30;
  double min_width = 12;   ///< Smallest marker side accepted (px).
  double max_width = 400;  ///< Largest (px).
  /// Expected side (px) and the tolerance around it (relative); 0: any width in [min, max].
  double expected_width = 0, width_tolerance = 0.35;
  double max_side_ratio = 1.25;  ///< Longest over shortest side.
  double max_corner_angle = 20;  ///< Largest departure of a corner from 90 deg (deg).
  double min_contrast = 6;       ///< Edge contrast over the image noise, smallest accepted.
  double max_edge_rms = 0.35;    ///< RMS distance of edge points to their fitted line (px).
  /// Largest difference between the colours outside the four edges (grey levels): a hand across
  /// an edge changes that edge's outside colour.
  double max_surround_difference = 45;
  double min_confidence = 0.5;  ///< Below: not found.
  bool subpixel = true;  ///< Refine the edges to sub-pixel lines (false: the contour's polygon).
};

/// One marker found in an image.
struct MarkerDetection {
  bool found = false;
  std::string reason;  ///< Why not found ("no red region", "2 candidates"...), or empty.
  /// Corners (px), in the order solvePnP's IPPE_SQUARE expects for the marker's frame:
  /// (-s/2, s/2), (s/2, s/2), (s/2, -s/2), (-s/2, -s/2). The red square's labelling is fixed
  /// up to its 90-degree symmetry by choosing the one closest to the image's axes (see
  /// orientMarkerCorners).
  std::array<Vec2, 4> corners;
  Vec2 centroid = Vec2::Zero();  ///< Centroid of the region (image moments of the contour; px).
  double width_px = 0;           ///< Side P of eqs (9)-(10): mean of the four sides (px).
  double area_px = 0;            ///< Area of the corner polygon (px^2).
  /// Scores in [0, 1] and their product, the confidence.
  double area_score = 0, squareness_score = 0, contrast_score = 0, fit_score = 0;
  double confidence = 0;
  double contrast = 0;  ///< Edge contrast over the noise.
  double edge_rms = 0;  ///< RMS of the edge points about their lines (px).
  /// Standard deviation of a corner (px), from the scatter of the edge points about their lines
  /// (a burst's: one frame's over sqrt(N)); solvePnP's uncertainty follows from it.
  double corner_sigma = 0;
  int candidates = 0;  ///< Red regions (or ArUco markers of the id) that were looked at.
  /// An edge whose every channel with contrast the sensor clipped (too much light for the
  /// exposure): its position is lost, the fit score is 0 (not found).
  bool saturated = false;
};

/// Finds the red square (the paper's Fig. 13: HSV colour segmentation, greyscale, contours,
/// centroid), then its corners to sub-pixel precision. Never throws on image content.
MarkerDetection detectRedSquare(const Image& image, const DetectorOptions& options = {});
/// Finds ArUco marker `id` of the dictionary (cv::aruco), corners refined as the red square's.
MarkerDetection detectAruco(const Image& image, const MarkerSpec& marker,
                            const DetectorOptions& options = {});
/// detectRedSquare or detectAruco by marker.kind.
MarkerDetection detectMarker(const Image& image, const MarkerSpec& marker,
                             const DetectorOptions& options = {});

/// The mean of a still marker's detections over a burst of frames: corners averaged (each frame
/// relabelled to the first's order), the other fields recomputed; N frames have 1/sqrt(N) of
/// one frame's noise. Not found when a frame missed the marker or a corner moved by more than
/// max_motion px from the mean (the marker was not still).
MarkerDetection averageDetections(const std::vector<MarkerDetection>& frames,
                                  const DetectorOptions& options = {}, double max_motion = 1.0);

/// Detector thresholds for a robot's marker: the side's range (px) from the nearest and farthest
/// marker positions over the workspace box (corners and orientation extremes, 15 % margin), so a
/// red square of another size is not taken for the marker.
DetectorOptions detectorFor(const RobotModel& robot, const CameraModel& camera,
                            const MarkerSpec& marker);

/// The paper's triangle-similarity calibration, from the home image (Sec. 6).
struct SimilarityHome {
  double marker_width = 0.070;    ///< L (m).
  double distance = 1.080;        ///< bZ_hp: camera to marker at home (m).
  double width_px = 0;            ///< P at home (px).
  double focal_px = 0;            ///< C_f = P bZ_hp / L (px), eq. (9) corrected (docs/vision.md).
  Vec2 centroid = Vec2::Zero();   ///< Marker centroid at home (px).
  Vec2 principal = Vec2::Zero();  ///< Image point the lateral positions are measured from (px).
};
/// C_f of eq. (9) in its consistent form C_f = P bZ_hp / L (px) (docs/vision.md: the text's
/// C_f / L = bZ_hp / P would give 1779 px from the paper's figures, not its 650.1).
double similarityFocal(double width_px, double distance, double marker_width);
/// The home reference from the home image's detection; principal: the calibrated principal
/// point, or the image centre of an uncalibrated camera.
SimilarityHome similarityHome(const MarkerDetection& home, double marker_width, double distance,
                              const Vec2& principal);

/// The paper's quantities for one frame.
struct SimilarityResult {
  Vec3 camera_position;  ///< Marker centre in the camera frame: (u-c) L/P, (v-c) L/P, C_f L/P (m).
  /// Eqs (8), (10), (11) as printed: 0X_a = aX_hp - aX_cp, 0Y_a = aY_hp - aY_cp (a: image frame,
  /// y up, real-world size), bZ_cp = C_f L / P, 0Z_b = (bZ_hp - bZ_cp) + d/2 (m).
  double X_a = 0, Y_a = 0, Z_cp = 0, Z_b = 0;
};
/// Eqs (8)-(11) for a detection; d: half the distance between the platforms (CUBE^2: 148 mm).
SimilarityResult locateSimilarity(const MarkerDetection& d, const SimilarityHome& home,
                                  double half_platform_distance);
/// The marker's displacement from home in the robot's frame: camera_to_frame's rotation times
/// the camera-frame displacement (for the paper's camera, looking down with the image's x along
/// -X, it is (0X_a, 0Y_a, 0Z_b - d/2) of (8)-(11)).
Vec3 similarityDisplacement(const CameraModel& camera, const SimilarityHome& home,
                            const SimilarityResult& r);

/// A marker's pose from its four corners.
struct MarkerPose {
  bool ok = false;
  RigidTransform marker_to_camera;
  double reprojection_error = 0;  ///< RMS over the corners (px).
  /// IPPE's other solution (the mirror tilt of a planar square) and its error.
  RigidTransform alternative;
  double alternative_error = 0;
  /// Both solutions fit about equally well (error ratio below ambiguity_ratio): the choice was
  /// made by the prior (continuity), not by the image.
  bool ambiguous = false;
  /// Standard deviations from the corners' (corner_sigma through the reprojection's Jacobian):
  /// of the rotation about its worst axis (rad) and of the marker centre's position along its
  /// worst direction (m); ambiguous: at least half the difference to the alternative.
  double rotation_std = 0, position_std = 0;
};
/// solvePnP (SOLVEPNP_IPPE_SQUARE, both solutions from solvePnPGeneric, each refined by
/// Levenberg-Marquardt): the lower reprojection error wins unless the two are within
/// `ambiguity_ratio`, when the one closer to `prior` (the previous or the expected rotation,
/// marker to camera) wins.
MarkerPose solveMarkerPose(const MarkerDetection& d, const CameraModel& camera, double size,
                           const std::optional<Mat3>& prior = std::nullopt,
                           double ambiguity_ratio = 1.5);

/// Relabels the corners of a 4-fold symmetric square so that its rotation (marker to camera) is
/// the one closest to `expected` among the four.
void orientMarkerCorners(MarkerDetection& d, const CameraModel& camera, double size,
                         const Mat3& expected);

/// The platform's pose in the robot's frame from a marker's pose: camera_to_frame x
/// marker_to_camera x marker_to_platform^-1, as pose coordinates of the robot's motion pattern
/// (3T: the position; 3R3T: x, y, z, roll, pitch, yaw with R = Rz Ry Rx). Throws for planar
/// patterns.
Pose platformPose(const RobotModel& robot, const CameraModel& camera, const MarkerSpec& marker,
                  const RigidTransform& marker_to_camera);
/// The platform's transform (platform to frame) at pose x.
RigidTransform platformTransform(const RobotModel& robot, const Pose& x);

/// What the pose source reports for one frame (or burst).
struct MarkerLocation {
  bool found = false;
  std::string reason;         ///< Why not found.
  MarkerDetection detection;  ///< Corners (oriented), centroid, width, scores.
  MarkerPose pose;            ///< Marker to camera.
  Pose platform;              ///< locatePlatform: the platform's pose in the robot's coordinates.
  /// detection.confidence times the reprojection score (1 - (error / max_reprojection)^2).
  double confidence = 0;
};
/// The rotation (marker to camera) of a marker facing the camera, its x along the image's x and
/// its y up the image: the prior when nothing else is known.
Mat3 markerFacingCamera();
/// A detection's corners oriented toward `prior` (the red square's), solvePnP, the confidence
/// with the reprojection error; not found below options.min_confidence or beyond
/// max_reprojection (px).
MarkerLocation locateMarker(const CameraModel& camera, const MarkerSpec& marker,
                            const MarkerDetection& detection, const DetectorOptions& options,
                            const Mat3& prior, double max_reprojection = 0.5);
/// locateMarker with the prior of the robot (the previous rotation of the marker in the camera;
/// none: the one at the robot's home), then the platform's pose.
MarkerLocation locatePlatform(const RobotModel& robot, const CameraModel& camera,
                              const MarkerSpec& marker, const MarkerDetection& detection,
                              const DetectorOptions& options = {},
                              const std::optional<Mat3>& prior = std::nullopt,
                              double max_reprojection = 0.5);
/// The marker's rotation in the camera at pose x (the prior of locatePlatform).
Mat3 expectedMarkerRotation(const RobotModel& robot, const CameraModel& camera,
                            const MarkerSpec& marker, const Pose& x);

/// A sweep of rendered frames over a robot's workspace box (docs/vision.md, "Accuracy"): the
/// test of the pipeline and `cablekit vision sweep`.
struct VisionSweepOptions {
  int poses = 200;           ///< Poses, uniform in the workspace box.
  int burst = 1;             ///< Frames per pose, averaged (averageDetections) before the pose.
  bool orientations = true;  ///< Sample the box's orientations (false: the home orientation).
  double max_noise = 5;      ///< Noise sigma uniform in [0, max] (grey levels)...
  double max_blur = 1.5;     ///< ...blur sigma uniform in [0, max] (px)...
  double min_light = 0.35, max_light = 1.6;  ///< ...light gain log-uniform in [min, max];
  /// every 4th pose takes the worst: max noise, max blur, the dimmest or brightest light.
  int hidden = 20;  ///< Further frames with the marker hidden (a hand over it, or taken off).
  unsigned long long seed = 1;
  MarkerSpec marker;  ///< Its mount: defaultMarkerMount when left at identity.
  /// The camera the frames are rendered with; the one given to sweepWorkspace is the estimate
  /// the pipeline uses (a calibration). Empty name: the same camera.
  std::optional<CameraModel> render_camera;
};
/// Per-frame (or per-burst) errors against the renderer's ground truth.
struct VisionSweepResult {
  int frames = 0, detected = 0;            ///< Marker in view / found.
  int hidden_frames = 0, false_poses = 0;  ///< Marker hidden / a pose reported anyway.
  int ambiguous = 0;                       ///< IPPE's two solutions fitted equally well.
  std::vector<double> corner_px;           ///< Corner errors (px).
  std::vector<double> similarity_lateral;  ///< (8): lateral error of the displacement (m).
  std::vector<double> similarity_depth;    ///< (10)-(11): depth error over the distance.
  /// Marker centre error (m) and rotation error (rad), in the robot's frame through the
  /// camera's camera_to_frame (for the rendering camera itself: the camera-frame errors).
  std::vector<double> pnp_position;
  std::vector<double> pnp_angle;
  std::vector<double> platform_position;  ///< Platform origin error, robot frame (m).
  /// The pose's own uncertainty (MarkerPose's rotation_std, position_std), and how many poses
  /// were within three of it in both.
  std::vector<double> pnp_rotation_std, pnp_position_std;
  int within_3_std = 0;
  std::vector<std::string> misses;  ///< Why frames in view were not found.
};
VisionSweepResult sweepWorkspace(const RobotModel& robot, const CameraModel& camera,
                                 const VisionSweepOptions& options = {});

/// Median, 95th percentile and maximum of values (0s for none).
struct Distribution {
  double median = 0, p95 = 0, max = 0;
  size_t n = 0;
};
Distribution distribution(std::vector<double> values);

/// camera_to_frame from marker poses seen at known platform poses: Kabsch on the marker centres
/// (camera frame from solvePnP, robot frame from the kinematics). rms: residual (m). Throws with
/// fewer than 3 poses or collinear marker positions.
RigidTransform calibrateCameraToFrame(const RobotModel& robot, const MarkerSpec& marker,
                                      const std::vector<Pose>& poses,
                                      const std::vector<RigidTransform>& marker_to_camera,
                                      double* rms = nullptr);

}  // namespace cablekit
