// The requirements profile's reader (requirements.hpp); the check itself is in radio_map.cpp, beside the one pass
// over the APs it shares with the heatmap layers and the gaps.
#include "radiomap/radio/requirements.hpp"

#include "radiomap/error.hpp"
#include "radiomap/io/json_reader.hpp"
#include "radiomap/io/text.hpp"

namespace radiomap::radio {

RequirementsProfile parse_requirements(const std::string& json_text, const std::string& source) {
  const nlohmann::json doc = io::parse_json_object(json_text, source, " of requirements");
  const io::JsonReader r(source);
  r.known_keys(
      doc, {"name", "description", "min_rssi_dbm", "min_second_rssi_dbm", "min_aps", "aps_rssi_dbm", "min_area_share"},
      "");
  RequirementsProfile p;
  p.name = r.string(doc, "name", "", p.name);
  p.description = r.string(doc, "description", "", "");
  if (const auto* v = io::JsonReader::optional(doc, "min_rssi_dbm"))
    p.min_rssi_dbm = r.number_in(*v, "min_rssi_dbm", -120, 0);
  if (const auto* v = io::JsonReader::optional(doc, "min_second_rssi_dbm"))
    p.min_second_rssi_dbm = r.number_in(*v, "min_second_rssi_dbm", -120, 0);
  if (const auto* v = io::JsonReader::optional(doc, "min_aps"))
    p.min_aps = static_cast<int>(r.integer(*v, "min_aps", 0, 64));
  if (const auto* v = io::JsonReader::optional(doc, "aps_rssi_dbm"))
    p.aps_rssi_dbm = r.number_in(*v, "aps_rssi_dbm", -120, 0);
  if (const auto* v = io::JsonReader::optional(doc, "min_area_share"))
    p.min_area_share = r.number_in(*v, "min_area_share", 0, 1);
  if (std::isnan(p.min_rssi_dbm) && std::isnan(p.min_second_rssi_dbm) && p.min_aps == 0)
    throw InputError(source, "no criterion: give min_rssi_dbm, min_second_rssi_dbm or min_aps");
  return p;
}

RequirementsProfile load_requirements(const std::string& path) { return parse_requirements(io::read_file(path), path); }

}  // namespace radiomap::radio
