#pragma once
// Conversions of a C3D recording to the exchange formats: markers for .trc, force
// platforms for .mot/.sto (OpenSim's external-loads columns), analog channels for CSV.
#include <string>
#include <vector>

#include "io/c3d.hpp"
#include "io/forceplate.hpp"
#include "io/opensim.hpp"
#include "io/table.hpp"

namespace longjump {

/// Column names made unique and CSV-safe: blanks and commas become '_', a repeated name
/// gets "_2", "_3", ...; an empty name becomes `fallback<N>`.
std::vector<std::string> uniqueColumnNames(const std::vector<std::string>& names,
                                           const std::string& fallback);

/// The file's markers (lab frame, metres; duplicate labels made unique).
opensim::MarkerData markersFromC3d(const c3d::File& file);

/// One row per analog sample: `time`, then per plate k (1-based, as in the file)
/// ground_force_<k>_vx/vy/vz (N), ground_force_<k>_px/py/pz (m, the centre of pressure;
/// the plate's centre where the plate is unloaded) and ground_torque_<k>_x/y/z (N m, the
/// free moment), all in the lab frame: OpenSim's external-loads layout.
Table forcePlateTable(const std::vector<c3d::ForcePlateData>& plates);

/// `time` and one column per analog channel (scaled, in ANALOG:UNITS).
Table analogTable(const c3d::File& file);

}  // namespace longjump
