#include "io/trajectory_table.hpp"

#include "model/state_layout.hpp"
#include "model/workspace.hpp"

namespace longjump {

Table makeTrajectoryTable(const Model& model, const std::vector<TrajectoryRow>& rows,
                          const std::vector<std::string>& phaseLabels,
                          const std::string& producer) {
  std::vector<std::string> names = {"t", "phase"};
  for (const auto& x : StateLayout(model).names()) names.push_back(x);
  for (const char* c :
       {"com_x", "com_y", "com_z", "com_vx", "com_vy", "com_vz", "grf_x", "grf_y", "grf_z"})
    names.push_back(c);
  const int base = static_cast<int>(names.size());
  for (const auto& g : model.segments())
    for (const char* a : {"_origin_x", "_origin_y", "_origin_z"}) names.push_back(g.name + a);
  for (const auto& p : model.points())
    for (const char* a : {"_x", "_y", "_z"}) names.push_back(p.name + a);
  Eigen::MatrixXd data(rows.size(), names.size());
  ModelWorkspace ws(model);
  for (size_t i = 0; i < rows.size(); ++i) {
    const TrajectoryRow& s = rows[i];
    Eigen::RowVectorXd row(names.size());
    row.head(base) << s.t, s.phase, s.q.transpose(), s.qdot.transpose(), s.tau.transpose(),
        s.com.transpose(), s.comVelocity.transpose(), s.grf.transpose();
    ws.setQ(s.q);
    int c = base;
    for (size_t g = 0; g < model.segments().size(); ++g, c += 3)
      row.segment<3>(c) = ws.segmentOrigin(static_cast<int>(g)).transpose();
    for (size_t p = 0; p < model.points().size(); ++p, c += 3)
      row.segment<3>(c) = ws.pointPosition(static_cast<int>(p)).transpose();
    data.row(i) = row;
  }
  Table t(names, data);
  std::string tree = "segments:";
  for (const auto& g : model.segments()) tree += " " + g.name + "<" + g.parent;
  std::string points = "points:";
  for (const auto& p : model.points()) points += " " + p.name + "@" + p.segment;
  std::string legend = "phases:";
  for (size_t k = 0; k < phaseLabels.size(); ++k)
    legend += " " + std::to_string(k) + "=" + phaseLabels[k];
  t.comments = {producer, legend, tree, points,
                "units: s, rad, m, rad/s, m/s, N m, N; grf is the ground reaction force on the "
                "athlete; *_origin_* are joint centres, world frame"};
  return t;
}

}  // namespace longjump
