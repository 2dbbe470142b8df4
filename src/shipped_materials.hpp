// Private: the shipped materials database and its schema, embedded at build time by
// tools/embed_materials_db.cpp from materials_db/materials.csv and materials_db/schema.sql.
#pragma once

#include <cstddef>

namespace grainscale::detail {

/// The serialized SQLite database file (open it with sqlite3_deserialize, read-only).
extern const unsigned char kShippedMaterialsDb[];
extern const std::size_t kShippedMaterialsDbSize;
/// The text of materials_db/schema.sql (creates a user database).
extern const char kMaterialsSchemaSql[];
/// Number of rows in the shipped table.
extern const int kShippedMaterialsCount;

}  // namespace grainscale::detail
