// grainscale/material_formats.hpp — materials as CSV (the columns of materials_db/materials.csv)
// and as JSON (the keys of docs/materials.md), both ways: what `grainscale materials import` and
// `export` read and write.
#pragma once

#include <string>
#include <vector>

#include "grainscale/material.hpp"

namespace grainscale {

/// Rows of a materials CSV file (RFC 4180; header with the column names of materials_db/README.md;
/// only name, category, youngs_modulus_pa, density_kg_m3 and source are required columns; an empty
/// field is NULL). `file_label` prefixes errors: "<file> row 3 (line 4): <field> ...". Each row is
/// validated; uniqueness is checked when adding. `row_labels` receives one label per row.
std::vector<Material> parse_materials_csv(const std::string& text, const std::string& file_label,
                                          std::vector<std::string>* row_labels = nullptr);
/// Rows of a materials JSON document: an array of objects, or an object {"materials": [...]} as
/// written by materials_to_json(). Unknown keys are errors; `origin` and
/// `elastic_constant_m2_s2` are accepted and ignored (they are derived).
std::vector<Material> parse_materials_json(const std::string& text, const std::string& file_label,
                                           std::vector<std::string>* row_labels = nullptr);
/// CSV with the shipped file's 18 columns, header first; parse_materials_csv() reads it back.
std::string materials_to_csv(const std::vector<Material>& materials);
/// One JSON object per material (keys in docs/materials.md).
std::string material_to_json(const Material& material);
/// {"count": N, "materials": [...]}; parse_materials_json() reads it back.
std::string materials_to_json(const std::vector<Material>& materials);

}  // namespace grainscale
