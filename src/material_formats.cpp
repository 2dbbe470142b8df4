// Materials as CSV (the shipped file's columns) and as JSON (the CLI's keys), both ways.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "csv.hpp"
#include "grainscale/error.hpp"
#include "grainscale/material_formats.hpp"
#include "material_table.hpp"
#include "grainscale/numeric_format.hpp"
#include "json_checked.hpp"

namespace grainscale {
namespace {

using detail::kMaterialColumns;
using nlohmann::json;

bool is_required_column(const std::string& c) {
  return c == "name" || c == "category" || c == "youngs_modulus_pa" || c == "density_kg_m3" || c == "source";
}

std::string column_list() {
  std::string s;
  for (const char* c : kMaterialColumns) s += (s.empty() ? "" : ", ") + std::string(c);
  return s;
}

std::optional<double> parse_number(const std::string& text, const std::string& ctx, const std::string& field) {
  if (text.empty()) return std::nullopt;
  std::string problem;
  const std::optional<double> v = parse_decimal(text, problem);
  if (!v) throw InputError(ctx + field + " = '" + text + "' is not a finite number: it " + problem);
  return v;
}

// Shortest round-trip number in the shipped file's style: "2.06e11", "0.29", "1e-05" -> "1e-5".
std::string csv_number(double v) {
  std::string s = format_number(v);
  const auto e = s.find('e');
  if (e == std::string::npos) return s;
  std::string mantissa = s.substr(0, e);
  std::string exponent = s.substr(e + 1);
  std::string sign;
  if (!exponent.empty() && (exponent[0] == '+' || exponent[0] == '-')) {
    if (exponent[0] == '-') sign = "-";
    exponent.erase(0, 1);
  }
  while (exponent.size() > 1 && exponent[0] == '0') exponent.erase(0, 1);
  return mantissa + "e" + sign + exponent;
}

std::string csv_optional(const std::optional<double>& v) { return v ? csv_number(*v) : std::string(); }

nlohmann::ordered_json json_number(const std::optional<double>& v) {
  return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
}
nlohmann::ordered_json json_text(const std::string& s) {
  return s.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(s);
}

// ---- JSON reading ---------------------------------------------------------------------------

std::optional<double> json_optional_number(const json& obj, const char* key, const std::string& ctx,
                                           const std::string& pointer) {
  const auto it = obj.find(key);
  if (it == obj.end() || it->is_null()) return std::nullopt;
  if (!it->is_number()) {
    throw InputError(ctx + key + " (" + pointer + "/" + key + ") must be a number or null, got " +
                     detail::json_excerpt(*it));
  }
  return it->get<double>();
}

std::string json_optional_text(const json& obj, const char* key, const std::string& ctx, const std::string& pointer) {
  const auto it = obj.find(key);
  if (it == obj.end() || it->is_null()) return {};
  if (!it->is_string()) {
    throw InputError(ctx + key + " (" + pointer + "/" + key + ") must be a string or null, got " +
                     detail::json_excerpt(*it));
  }
  return it->get<std::string>();
}

void require_key(const json& obj, const char* key, const std::string& ctx, const std::string& pointer) {
  if (!obj.contains(key) || obj.at(key).is_null()) {
    throw InputError(ctx + key + " (" + pointer + "/" + key + ") is required");
  }
}

Material material_of_json(const json& obj, const std::string& ctx, const std::string& pointer) {
  static const std::set<std::string> allowed{"name",
                                             "aliases",
                                             "category",
                                             "youngs_modulus_pa",
                                             "poisson_ratio",
                                             "density_kg_m3",
                                             "damping_s",
                                             "damping_source",
                                             "friction",
                                             "friction_source",
                                             "surface_energy_j_m2",
                                             "surface_energy_source",
                                             "restitution",
                                             "restitution_source",
                                             "source",
                                             "notes",
                                             "origin",
                                             "elastic_constant_m2_s2",
                                             "damping_uncertainty_s",
                                             "damping_flag",
                                             "yield_strength_pa",
                                             "yield_strength_uncertainty_pa",
                                             "yield_strength_source",
                                             "surface_energy_uncertainty_j_m2"};
  if (!obj.is_object()) throw InputError(ctx + "(" + pointer + ") must be an object, got " + detail::json_excerpt(obj));
  for (const auto& item : obj.items()) {
    if (!allowed.count(item.key())) {
      throw InputError(ctx + "unknown key '" + item.key() + "' (" + pointer + "/" + item.key() + ")");
    }
  }
  for (const char* key : {"name", "category", "youngs_modulus_pa", "density_kg_m3", "source"}) {
    require_key(obj, key, ctx, pointer);
  }
  Material m;
  m.name = json_optional_text(obj, "name", ctx, pointer);
  if (const auto it = obj.find("aliases"); it != obj.end() && !it->is_null()) {
    if (!it->is_array()) throw InputError(ctx + "aliases (" + pointer + "/aliases) must be an array of strings");
    for (std::size_t i = 0; i < it->size(); ++i) {
      if (!(*it)[i].is_string()) {
        throw InputError(ctx + "aliases (" + pointer + "/aliases/" + std::to_string(i) + ") must be a string");
      }
      m.aliases.push_back((*it)[i].get<std::string>());
    }
  }
  m.category = json_optional_text(obj, "category", ctx, pointer);
  m.youngs_modulus_pa = *json_optional_number(obj, "youngs_modulus_pa", ctx, pointer);
  m.poisson_ratio = json_optional_number(obj, "poisson_ratio", ctx, pointer);
  m.density_kg_m3 = *json_optional_number(obj, "density_kg_m3", ctx, pointer);
  m.damping_s = json_optional_number(obj, "damping_s", ctx, pointer);
  m.damping_source = json_optional_text(obj, "damping_source", ctx, pointer);
  m.friction = json_optional_number(obj, "friction", ctx, pointer);
  m.friction_source = json_optional_text(obj, "friction_source", ctx, pointer);
  m.surface_energy_j_m2 = json_optional_number(obj, "surface_energy_j_m2", ctx, pointer);
  m.surface_energy_source = json_optional_text(obj, "surface_energy_source", ctx, pointer);
  m.damping_uncertainty_s = json_optional_number(obj, "damping_uncertainty_s", ctx, pointer);
  m.damping_flag = json_optional_text(obj, "damping_flag", ctx, pointer);
  m.yield_strength_pa = json_optional_number(obj, "yield_strength_pa", ctx, pointer);
  m.yield_strength_uncertainty_pa = json_optional_number(obj, "yield_strength_uncertainty_pa", ctx, pointer);
  m.yield_strength_source = json_optional_text(obj, "yield_strength_source", ctx, pointer);
  m.surface_energy_uncertainty_j_m2 = json_optional_number(obj, "surface_energy_uncertainty_j_m2", ctx, pointer);
  if (const auto it = obj.find("restitution"); it != obj.end() && !it->is_null()) {
    const std::string rp = pointer + "/restitution";
    if (!it->is_object()) {
      throw InputError(ctx + "restitution (" + rp + ") must be an object {value, speed_m_s, radius_m} or null");
    }
    for (const auto& item : it->items()) {
      if (item.key() != "value" && item.key() != "speed_m_s" && item.key() != "radius_m") {
        throw InputError(ctx + "unknown key '" + item.key() + "' (" + rp + "/" + item.key() + ")");
      }
    }
    const auto value = json_optional_number(*it, "value", ctx + "restitution.", rp);
    if (!value) throw InputError(ctx + "restitution.value (" + rp + "/value) is required");
    m.restitution = MeasuredRestitution{*value, json_optional_number(*it, "speed_m_s", ctx + "restitution.", rp),
                                        json_optional_number(*it, "radius_m", ctx + "restitution.", rp)};
  }
  m.restitution_source = json_optional_text(obj, "restitution_source", ctx, pointer);
  m.source = json_optional_text(obj, "source", ctx, pointer);
  m.notes = json_optional_text(obj, "notes", ctx, pointer);
  m.origin = MaterialOrigin::user;
  return m;
}

}  // namespace

std::vector<Material> parse_materials_csv(const std::string& text, const std::string& file_label,
                                          std::vector<std::string>* row_labels) {
  const std::vector<detail::CsvRecord> records = detail::parse_csv(text, file_label);
  if (records.empty()) throw InputError(file_label + ": empty file: a header line with the column names is required");
  const auto& header = records.front().fields;
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < header.size(); ++i) {
    bool known = false;
    for (const char* c : kMaterialColumns) known = known || header[i] == c;
    if (!known) {
      throw InputError(file_label + " line 1 (header): unknown column '" + header[i] + "' (allowed: " + column_list() +
                       ")");
    }
    if (!index.emplace(header[i], i).second) {
      throw InputError(file_label + " line 1 (header): column '" + header[i] + "' appears twice");
    }
  }
  for (const char* c : kMaterialColumns) {
    if (is_required_column(c) && !index.count(c)) {
      throw InputError(file_label + " line 1 (header): required column '" + std::string(c) + "' is missing");
    }
  }

  std::vector<Material> out;
  for (std::size_t r = 1; r < records.size(); ++r) {
    const auto& rec = records[r];
    const std::string label = file_label + " row " + std::to_string(r) + " (line " + std::to_string(rec.line) + ")";
    const std::string ctx = label + ": ";
    if (rec.fields.size() != header.size()) {
      throw InputError(ctx + "has " + std::to_string(rec.fields.size()) + " fields, the header has " +
                       std::to_string(header.size()));
    }
    auto field = [&](const char* column) -> std::string {
      const auto it = index.find(column);
      return it == index.end() ? std::string() : rec.fields[it->second];
    };
    auto required_number = [&](const char* column) {
      const auto v = parse_number(field(column), ctx, column);
      if (!v) throw InputError(ctx + column + " is empty: a value is required");
      return *v;
    };
    Material m;
    m.name = field("name");
    m.aliases = detail::split_aliases(field("aliases"));
    m.category = field("category");
    m.youngs_modulus_pa = required_number("youngs_modulus_pa");
    m.poisson_ratio = parse_number(field("poisson_ratio"), ctx, "poisson_ratio");
    m.density_kg_m3 = required_number("density_kg_m3");
    m.damping_s = parse_number(field("damping_s"), ctx, "damping_s");
    m.damping_source = field("damping_source");
    m.friction = parse_number(field("friction"), ctx, "friction");
    m.friction_source = field("friction_source");
    m.surface_energy_j_m2 = parse_number(field("surface_energy_j_m2"), ctx, "surface_energy_j_m2");
    m.surface_energy_source = field("surface_energy_source");
    const auto e = parse_number(field("restitution"), ctx, "restitution");
    const auto speed = parse_number(field("restitution_speed_m_s"), ctx, "restitution_speed_m_s");
    const auto radius = parse_number(field("restitution_radius_m"), ctx, "restitution_radius_m");
    if (e) {
      m.restitution = MeasuredRestitution{*e, speed, radius};
    } else if (speed || radius) {
      throw InputError(ctx + (speed ? "restitution_speed_m_s" : "restitution_radius_m") +
                       " is set but restitution is empty: the measurement conditions need the value");
    }
    m.restitution_source = field("restitution_source");
    m.source = field("source");
    m.notes = field("notes");
    m.damping_uncertainty_s = parse_number(field("damping_uncertainty_s"), ctx, "damping_uncertainty_s");
    m.damping_flag = field("damping_flag");
    m.yield_strength_pa = parse_number(field("yield_strength_pa"), ctx, "yield_strength_pa");
    m.yield_strength_uncertainty_pa =
        parse_number(field("yield_strength_uncertainty_pa"), ctx, "yield_strength_uncertainty_pa");
    m.yield_strength_source = field("yield_strength_source");
    m.surface_energy_uncertainty_j_m2 =
        parse_number(field("surface_energy_uncertainty_j_m2"), ctx, "surface_energy_uncertainty_j_m2");
    m.origin = MaterialOrigin::user;
    m.validate(ctx);
    out.push_back(std::move(m));
    if (row_labels) row_labels->push_back(label);
  }
  return out;
}

std::vector<Material> parse_materials_json(const std::string& text, const std::string& file_label,
                                           std::vector<std::string>* row_labels) {
  json doc;
  try {
    doc = detail::parse_json_checked(text);
  } catch (const InputError& e) {  // a duplicate key, named by its pointer
    throw InputError(file_label + ": " + e.what());
  } catch (const json::parse_error& e) {
    throw InputError(file_label + ": not valid JSON: " + e.what());
  } catch (const json::out_of_range& e) {  // a number that overflows a double (9e999)
    throw InputError(file_label + ": not valid JSON: number overflow: " + e.what());
  }
  const json* rows = &doc;
  std::string base;
  if (doc.is_object()) {
    for (const auto& item : doc.items()) {
      if (item.key() != "materials" && item.key() != "count") {
        throw InputError(file_label + ": unknown key '" + item.key() + "' (/" + item.key() +
                         "); expected {\"materials\": [...]}");
      }
    }
    if (!doc.contains("materials")) throw InputError(file_label + ": /materials is required");
    rows = &doc.at("materials");
    base = "/materials";
  }
  if (!rows->is_array()) {
    throw InputError(file_label + ": " + (base.empty() ? "the document" : base) +
                     " must be an array of material objects");
  }
  std::vector<Material> out;
  for (std::size_t i = 0; i < rows->size(); ++i) {
    const std::string pointer = base + "/" + std::to_string(i);
    const std::string label = file_label + " row " + std::to_string(i + 1) + " (" + pointer + ")";
    Material m = material_of_json((*rows)[i], label + ": ", pointer);
    m.validate(label + ": ");
    out.push_back(std::move(m));
    if (row_labels) row_labels->push_back(label);
  }
  return out;
}

std::string materials_to_csv(const std::vector<Material>& materials) {
  std::string out;
  for (std::size_t i = 0; i < kMaterialColumns.size(); ++i) out += (i ? "," : "") + std::string(kMaterialColumns[i]);
  out += '\n';
  for (const auto& m : materials) {
    const std::vector<std::string> fields{m.name,
                                          detail::join_aliases(m.aliases),
                                          m.category,
                                          csv_number(m.youngs_modulus_pa),
                                          csv_optional(m.poisson_ratio),
                                          csv_number(m.density_kg_m3),
                                          csv_optional(m.damping_s),
                                          m.damping_source,
                                          csv_optional(m.friction),
                                          m.friction_source,
                                          csv_optional(m.surface_energy_j_m2),
                                          m.surface_energy_source,
                                          m.restitution ? csv_number(m.restitution->value) : std::string(),
                                          csv_optional(m.restitution ? m.restitution->speed_m_s : std::nullopt),
                                          csv_optional(m.restitution ? m.restitution->radius_m : std::nullopt),
                                          m.restitution_source,
                                          m.source,
                                          m.notes,
                                          csv_optional(m.damping_uncertainty_s),
                                          m.damping_flag,
                                          csv_optional(m.yield_strength_pa),
                                          csv_optional(m.yield_strength_uncertainty_pa),
                                          m.yield_strength_source,
                                          csv_optional(m.surface_energy_uncertainty_j_m2)};
    for (std::size_t i = 0; i < fields.size(); ++i) out += (i ? "," : "") + detail::csv_field(fields[i]);
    out += '\n';
  }
  return out;
}

namespace {
// ordered_json keeps the keys in the documented order (docs/materials.md).
nlohmann::ordered_json material_json(const Material& m) {
  nlohmann::ordered_json j;
  j["name"] = m.name;
  j["aliases"] = m.aliases;
  j["category"] = m.category;
  j["youngs_modulus_pa"] = m.youngs_modulus_pa;
  j["poisson_ratio"] = json_number(m.poisson_ratio);
  j["density_kg_m3"] = m.density_kg_m3;
  j["elastic_constant_m2_s2"] = json_number(m.elastic_constant_m2_s2());
  j["damping_s"] = json_number(m.damping_s);
  j["damping_source"] = json_text(m.damping_source);
  j["damping_uncertainty_s"] = json_number(m.damping_uncertainty_s);
  j["damping_flag"] = json_text(m.damping_flag);
  j["friction"] = json_number(m.friction);
  j["friction_source"] = json_text(m.friction_source);
  j["surface_energy_j_m2"] = json_number(m.surface_energy_j_m2);
  j["surface_energy_source"] = json_text(m.surface_energy_source);
  j["surface_energy_uncertainty_j_m2"] = json_number(m.surface_energy_uncertainty_j_m2);
  j["yield_strength_pa"] = json_number(m.yield_strength_pa);
  j["yield_strength_uncertainty_pa"] = json_number(m.yield_strength_uncertainty_pa);
  j["yield_strength_source"] = json_text(m.yield_strength_source);
  if (m.restitution) {
    j["restitution"] = {{"value", m.restitution->value},
                        {"speed_m_s", json_number(m.restitution->speed_m_s)},
                        {"radius_m", json_number(m.restitution->radius_m)}};
  } else {
    j["restitution"] = nullptr;
  }
  j["restitution_source"] = json_text(m.restitution_source);
  j["source"] = m.source;
  j["notes"] = json_text(m.notes);
  j["origin"] = to_string(m.origin);
  return j;
}
}  // namespace

std::string material_to_json(const Material& material) { return material_json(material).dump(); }

std::string materials_to_json(const std::vector<Material>& materials) {
  nlohmann::ordered_json doc;
  doc["count"] = materials.size();
  doc["materials"] = nlohmann::ordered_json::array();
  for (const auto& m : materials) doc["materials"].push_back(material_json(m));
  return doc.dump(2);
}

}  // namespace grainscale
