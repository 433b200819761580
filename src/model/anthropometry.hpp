#pragma once
// de Leva (1996) segment inertia parameters (J. Biomech. 29(9):1223-1230, Table 4) and the
// geometric proportions de Leva does not give (data/anthropometry/proportions.toml), read
// from the project's data files.
#include <filesystem>
#include <map>
#include <string>

#include "model/subject.hpp"

namespace longjump {

/// One row of de Leva's Table 4 (primary endpoints).
struct DeLevaSegment {
  double length_m_ref = 0;    ///< mean length of de Leva's reference subjects
  double mass_fraction = 0;   ///< of body mass
  double com_fraction = 0;    ///< CoM from the ORIGIN endpoint, fraction of segment length
  double r_sagittal = 0;      ///< radius of gyration about the antero-posterior axis / length
  double r_transverse = 0;    ///< ... about the medio-lateral axis / length
  double r_longitudinal = 0;  ///< ... about the long axis / length
};

struct BodyProportions {
  double ankle_height_per_height = 0;
  double hip_width_per_height = 0;
  double shoulder_width_per_height = 0;
  double shoulder_height_per_height = 0;
  double hip_spacing_per_hip_width = 0;
  double shoulder_spacing_per_shoulder_width = 0;
  double ankle_from_heel_per_foot_length = 0;
  double ball_from_heel_per_foot_length = 0;
  double foot_com_height_per_ankle_height = 0;
  double reference_stature_male_m = 0;
  double reference_stature_female_m = 0;
};

class Anthropometry {
 public:
  /// Reads <root>/data/anthropometry/{deleva1996_table4.csv, proportions.toml}.
  static Anthropometry load(const std::filesystem::path& projectRoot);

  /// Segment names: head, upper_trunk, mid_trunk, lower_trunk, upper_arm, forearm, hand,
  /// thigh, shank, foot. Throws InputError for an unknown name.
  const DeLevaSegment& segment(Sex sex, const std::string& name) const;
  const BodyProportions& proportions() const { return proportions_; }
  double referenceStature(Sex sex) const;
  /// Sum of the mass fractions of the 16 segments (both sides counted): 1.0000 (male),
  /// 0.9999 (female) in the published table.
  double totalMassFraction(Sex sex) const;

 private:
  std::map<std::string, DeLevaSegment> male_, female_;
  BodyProportions proportions_;
};

}  // namespace longjump
