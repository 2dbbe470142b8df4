// The Material record: its rules (the same as the CHECK constraints of materials_db/schema.sql,
// checked here first so the message can name the field) and its contact-mechanics view.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "grainscale/error.hpp"
#include "grainscale/terminal_text.hpp"
#include "grainscale/material.hpp"
#include "name_key.hpp"
#include "grainscale/numeric_format.hpp"
#include "grainscale/validation.hpp"

namespace grainscale {
namespace {

bool blank(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isspace(c) != 0; });
}

bool has_edge_space(const std::string& s) {
  return !s.empty() &&
         (std::isspace(static_cast<unsigned char>(s.front())) || std::isspace(static_cast<unsigned char>(s.back())));
}

bool has_control_character(const std::string& s) {
  return std::any_of(s.begin(), s.end(), [](unsigned char c) { return c < 0x20 || c == 0x7f; });
}

// Offset of the first byte that breaks UTF-8 (RFC 3629: no overlong forms, no surrogates, at most
// U+10FFFF), or npos. Text fields are exported as JSON, which needs valid UTF-8.
std::size_t invalid_utf8_at(const std::string& s) {
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t len = utf8_sequence_length(s, i);
    if (len == 0) return i;
    i += len;
  }
  return std::string::npos;
}

void require_utf8(const std::string& ctx, const char* field, const std::string& text) {
  const std::size_t at = invalid_utf8_at(text);
  if (at == std::string::npos) return;
  char byte[8];
  std::snprintf(byte, sizeof byte, "0x%02X", static_cast<unsigned char>(text[at]));
  throw InputError(ctx + field + " is not valid UTF-8 (byte " + byte + " at offset " + std::to_string(at) +
                   "): save the file as UTF-8");
}

void require_source(const std::string& ctx, bool value_set, const char* field, const std::string& source,
                    const char* source_field) {
  if (value_set && blank(source)) {
    throw InputError(ctx + field + " is set but " + source_field + " is empty: every value needs its source");
  }
}

void check_word(const std::string& ctx, const char* field, const std::string& word) {
  if (blank(word)) throw InputError(ctx + field + " is empty: a non-blank text is required");
  if (has_edge_space(word)) {
    throw InputError(ctx + field + " = '" + word + "' has leading or trailing whitespace");
  }
  if (has_control_character(word)) {
    throw InputError(ctx + field + " = '" + word + "' contains a control character (e.g. a line break)");
  }
}

}  // namespace

const char* to_string(MaterialOrigin origin) { return origin == MaterialOrigin::shipped ? "shipped" : "user"; }

const std::vector<std::string>& material_categories() {
  static const std::vector<std::string> categories{"metal",     "ceramic", "glass", "mineral", "polymer",
                                                   "elastomer", "ice",     "wood",  "other"};
  return categories;
}

std::optional<double> Material::elastic_constant_m2_s2() const {
  if (!poisson_ratio) return std::nullopt;
  // K = Y / (rho (1 - nu^2)), the constant that similarity scales by alpha (Pöschel et al. 2001).
  return youngs_modulus_pa / (density_kg_m3 * (1.0 - *poisson_ratio * *poisson_ratio));
}

ElasticMaterial Material::to_elastic() const {
  if (!poisson_ratio) {
    throw InputError("material '" + name + "' has no Poisson ratio (poisson_ratio is NULL" +
                     (category == "wood" ? ": wood is orthotropic" : std::string()) +
                     "): give one explicitly to use it in a contact");
  }
  ElasticMaterial e;
  e.youngs_modulus_pa = youngs_modulus_pa;
  e.poisson_ratio = *poisson_ratio;
  e.density_kg_m3 = density_kg_m3;
  e.damping_s = damping_s;
  return e;
}

void Material::validate(const std::string& ctx) const {
  require_utf8(ctx, "name", name);
  for (const auto& alias : aliases) require_utf8(ctx, "aliases", alias);
  require_utf8(ctx, "source", source);
  require_utf8(ctx, "damping_source", damping_source);
  require_utf8(ctx, "friction_source", friction_source);
  require_utf8(ctx, "surface_energy_source", surface_energy_source);
  require_utf8(ctx, "restitution_source", restitution_source);
  require_utf8(ctx, "yield_strength_source", yield_strength_source);
  require_utf8(ctx, "notes", notes);
  check_word(ctx, "name", name);
  for (const auto& alias : aliases) {
    check_word(ctx, "aliases", alias);
    if (alias.find(';') != std::string::npos) {
      throw InputError(ctx + "aliases: alias '" + alias + "' contains ';', the alias separator");
    }
    if (detail::name_key(alias) == detail::name_key(name)) {
      throw InputError(ctx + "aliases: alias '" + alias + "' repeats the name");
    }
    if (std::count_if(aliases.begin(), aliases.end(), [&](const std::string& other) {
          return detail::name_key(other) == detail::name_key(alias);
        }) > 1) {
      throw InputError(ctx + "aliases: alias '" + alias + "' is listed twice");
    }
  }
  const auto& cats = material_categories();
  if (std::find(cats.begin(), cats.end(), category) == cats.end()) {
    std::string allowed;
    for (const auto& c : cats) allowed += (allowed.empty() ? "" : ", ") + c;
    throw InputError(ctx + "category = '" + category + "' is not allowed: must be one of " + allowed);
  }
  require_positive("youngs_modulus_pa", youngs_modulus_pa, "Pa", ctx);
  if (poisson_ratio) {
    require(std::isfinite(*poisson_ratio) && *poisson_ratio > -1.0 && *poisson_ratio < 0.5, "poisson_ratio",
            *poisson_ratio, "must lie in (-1, 0.5), or be empty when unknown", "", ctx);
  }
  require_positive("density_kg_m3", density_kg_m3, "kg/m^3", ctx);
  if (damping_s) require_non_negative("damping_s", *damping_s, "s", ctx);
  if (friction) require_non_negative("friction", *friction, "", ctx);
  if (surface_energy_j_m2) require_non_negative("surface_energy_j_m2", *surface_energy_j_m2, "J/m^2", ctx);
  if (restitution) {
    const double e = restitution->value;
    require(std::isfinite(e) && e > 0.0 && e <= 1.0, "restitution", e, "must lie in (0, 1]", "", ctx);
    if (restitution->speed_m_s) require_positive("restitution_speed_m_s", *restitution->speed_m_s, "m/s", ctx);
    if (restitution->radius_m) require_positive("restitution_radius_m", *restitution->radius_m, "m", ctx);
  }
  require_source(ctx, damping_s.has_value(), "damping_s", damping_source, "damping_source");
  require_source(ctx, friction.has_value(), "friction", friction_source, "friction_source");
  require_source(ctx, surface_energy_j_m2.has_value(), "surface_energy_j_m2", surface_energy_source,
                 "surface_energy_source");
  require_source(ctx, restitution.has_value(), "restitution", restitution_source, "restitution_source");
  if (damping_uncertainty_s) {
    require_positive("damping_uncertainty_s", *damping_uncertainty_s, "s", ctx);
    if (!damping_s) throw InputError(ctx + "damping_uncertainty_s is set but damping_s is empty");
  }
  if (!damping_flag.empty() && damping_flag != "single_point" && damping_flag != "inconsistent") {
    throw InputError(ctx + "damping_flag = '" + damping_flag +
                     "' is not allowed: must be empty, single_point or inconsistent");
  }
  if (!damping_flag.empty() && !damping_s) throw InputError(ctx + "damping_flag is set but damping_s is empty");
  if (yield_strength_pa) require_positive("yield_strength_pa", *yield_strength_pa, "Pa", ctx);
  require_source(ctx, yield_strength_pa.has_value(), "yield_strength_pa", yield_strength_source,
                 "yield_strength_source");
  if (yield_strength_uncertainty_pa) {
    require_positive("yield_strength_uncertainty_pa", *yield_strength_uncertainty_pa, "Pa", ctx);
    if (!yield_strength_pa)
      throw InputError(ctx + "yield_strength_uncertainty_pa is set but yield_strength_pa is empty");
  }
  if (surface_energy_uncertainty_j_m2) {
    require_positive("surface_energy_uncertainty_j_m2", *surface_energy_uncertainty_j_m2, "J/m^2", ctx);
    if (!surface_energy_j_m2) {
      throw InputError(ctx + "surface_energy_uncertainty_j_m2 is set but surface_energy_j_m2 is empty");
    }
  }
  if (blank(source)) {
    throw InputError(ctx +
                     "source is empty: the source of youngs_modulus_pa, poisson_ratio and "
                     "density_kg_m3 is required");
  }
}

}  // namespace grainscale
