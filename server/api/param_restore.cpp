#include "server/api/param_restore.hpp"

#include <cstdio>
#include <optional>

namespace krhr::server {
namespace {

std::string number_text(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

}  // namespace

RestoredParams restore_params(const controller::ParamSet& configured,
                              const std::vector<store::LiveParam>& stored) {
  RestoredParams out;
  out.values = configured;
  std::vector<controller::ParamId> taken;
  for (const store::LiveParam& p : stored) {
    const std::optional<controller::ParamId> id = controller::param_from_name(p.name);
    if (!id) {
      out.lines.push_back(p.name + ": not a parameter of this station, ignored");
      continue;
    }
    out.values[*id] = p.value;
    taken.push_back(*id);
  }
  // Partner rules hold for the whole result: drop stored values that break them, one at a
  // time, until every value passes (at most as many rounds as values taken).
  for (bool changed = true; changed;) {
    changed = false;
    for (auto it = taken.begin(); it != taken.end(); ++it) {
      const controller::ParamCheck check =
          controller::check_param(out.values, *it, out.values[*it]);
      if (check == controller::ParamCheck::kOk) continue;
      const controller::ParamInfo& info = controller::param_info(*it);
      out.lines.push_back(std::string(info.name) + ": stored value " +
                          number_text(out.values[*it]) + " refused (" +
                          std::string(controller::to_string(check)) + "), configured " +
                          number_text(configured[*it]) + " kept");
      out.values[*it] = configured[*it];
      taken.erase(it);
      changed = true;
      break;
    }
  }
  for (const controller::ParamId id : taken) {
    if (out.values[id] == configured[id]) continue;
    const controller::ParamInfo& info = controller::param_info(id);
    out.lines.push_back(std::string(info.name) + " " + number_text(out.values[id]) +
                        " (configured " + number_text(configured[id]) + ")");
    ++out.restored;
  }
  return out;
}

}  // namespace krhr::server
