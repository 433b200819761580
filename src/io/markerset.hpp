#pragma once
// A marker set: which recorded marker sits on which model segment, where (in the segment
// frame of docs/coordinates.md, for a subject of the file's reference height; positions
// scale with the subject's height), with what weight, and which anatomical landmarks a
// static trial can calibrate joint centres and segment lengths from. One file per marker
// protocol in data/markersets/, valid for both model variants (3d, 2d+); format in
// docs/io.md.
#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace longjump {

struct MarkerSetEntry {
  std::string name;                 ///< the marker's name in the set
  std::vector<std::string> labels;  ///< recording labels that mean it (first found wins)
  std::string segment;              ///< model segment ("thigh_r", "lower_trunk", ...)
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  ///< segment frame, reference height
  double weight = 1.0;                                   ///< weight in the dynamic fit
  double static_weight = 0.0;  ///< weight in the static (calibration) fit; 0 = not used
};

struct MarkerSet {
  std::string name;
  std::string description;
  std::filesystem::path file;
  double reference_height_m = 1.8;
  std::vector<MarkerSetEntry> markers;
  /// Markers whose mean defines the front and the back of the pelvis (heading of a static trial).
  std::vector<std::string> anterior, posterior;
  /// Anatomical landmarks for the static calibration: role -> marker name (docs/io.md).
  std::map<std::string, std::string> landmarks;

  int index(const std::string& name) const;  ///< -1 if absent
  /// The same set with positions scaled to a subject of height `height_m`.
  MarkerSet scaledTo(double height_m) const;
};

/// Reads and validates a marker-set file (unknown keys, duplicate markers, unknown
/// segment names for both variants, landmark roles naming absent markers: InputError).
MarkerSet loadMarkerSet(const std::filesystem::path& file);

/// "dorn2012" -> data/markersets/dorn2012.toml, or a path.
std::filesystem::path resolveMarkerSetFile(const std::string& nameOrPath,
                                           const std::filesystem::path& root);
/// The set in data/markersets/ whose labels the recording holds the largest share of (at
/// least half); throws InputError listing the sets and the recording's labels otherwise.
std::filesystem::path detectMarkerSetFile(const std::vector<std::string>& recordingLabels,
                                          const std::filesystem::path& root);

/// For each marker of the set, the index of its recording label (-1 if none is present).
std::vector<int> matchLabels(const MarkerSet& set, const std::vector<std::string>& recordingLabels);

}  // namespace longjump
