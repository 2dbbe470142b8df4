// grainscale/materials.hpp — everything about materials in one include, for downstream code and
// the Python module: the record (material.hpp), its CSV/JSON formats (material_formats.hpp) and
// the SQLite database (material_database.hpp). Inside the library and the CLI each file includes
// only the header it uses.
#pragma once

#include "grainscale/material.hpp"
#include "grainscale/material_database.hpp"
#include "grainscale/material_formats.hpp"
