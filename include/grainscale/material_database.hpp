// grainscale/material_database.hpp — the materials database: the shipped table (materials_db/,
// built into the library at compile time) plus an optional user database for additions.
//
//   grainscale::MaterialDatabase db(grainscale::default_user_db_path());
//   grainscale::Material steel = db.get("steel");            // InputError if unknown
//   auto best = db.search_by_elastic_constant(2.92e6);       // ranked by |log(K / K_target)|
//
// The shipped rows are read-only: they live in an in-memory copy of the embedded database. User
// rows live in an SQLite file (WAL mode, busy timeout); lookups see both, shipped rows first.
// Names and aliases are unique across both, compared case-insensitively (ASCII letters only, as
// SQLite's NOCASE). Every write (add, import) is one transaction: all rows or none.
// Columns, units and sourcing conventions: materials_db/README.md and docs/materials.md.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "grainscale/fluids.hpp"
#include "grainscale/material.hpp"
#include "grainscale/measurements.hpp"

namespace grainscale {

/// An inclusive range; an empty bound is open.
struct ValueRange {
  std::optional<double> min;
  std::optional<double> max;
  bool contains(double value) const;
  bool is_open() const { return !min && !max; }
};

/// Filter for MaterialDatabase::list(). Empty parts match everything; a range on nu or K never
/// matches a material whose nu is unknown.
struct MaterialFilter {
  std::optional<std::string> category;
  ValueRange youngs_modulus_pa;
  ValueRange poisson_ratio;
  ValueRange density_kg_m3;
  ValueRange elastic_constant_m2_s2;
  std::optional<MaterialOrigin> origin;
  /// Throws InputError naming the field for an unknown category or a min > max range.
  void validate() const;
};

/// One candidate of an elastic-constant search.
struct ElasticMatch {
  Material material;
  double elastic_constant_m2_s2 = 0.0;  ///< K of the candidate
  double log_ratio = 0.0;               ///< ln(K / K_target); the ranking uses its absolute value
  double mismatch_percent = 0.0;        ///< 100 (K / K_target - 1)
};

struct MaterialDatabaseOptions {
  /// The user database file; empty: shipped data only (writes then throw InputError).
  std::optional<std::string> user_db_path;
  /// How long a write waits for another process's write transaction, in [0, 600000] ms.
  int busy_timeout_ms = 5000;
  /// Create the user database's missing parent directories on the first write (used for the
  /// default XDG location; an explicit path must name an existing directory).
  bool create_parent_directories = false;
  /// Throws InputError naming the field, the value and the allowed range.
  void validate() const;
};

/// The shipped table plus the user database. Move-only; not safe for concurrent use from several
/// threads (open one per thread). Several processes may share one user database.
class MaterialDatabase {
 public:
  /// Newest user-database schema version this code reads and writes.
  /// Version 2 added damping_uncertainty_s, damping_flag, yield_strength_*, surface_energy_uncertainty_j_m2
  /// and the restitution_measurements and fluids tables; a version-1 user database is read as it
  /// is and upgraded by the first write.
  static constexpr int kSchemaVersion = 2;

  /// Opens the shipped data and, if `user_db_path` names an existing file, that user database.
  /// A missing user file is not an error (it is created by the first write). Throws DatabaseError
  /// (with SQLite's text) when the user file cannot be read, is not a grainscale materials
  /// database, or comes from a newer schema version.
  explicit MaterialDatabase(std::optional<std::string> user_db_path = std::nullopt);
  explicit MaterialDatabase(const MaterialDatabaseOptions& options);
  ~MaterialDatabase();
  MaterialDatabase(MaterialDatabase&&) noexcept;
  MaterialDatabase& operator=(MaterialDatabase&&) noexcept;
  MaterialDatabase(const MaterialDatabase&) = delete;
  MaterialDatabase& operator=(const MaterialDatabase&) = delete;

  /// The material whose name or one of whose aliases equals `name` (case-insensitive).
  std::optional<Material> find(const std::string& name) const;
  /// Like find(); throws InputError "unknown material 'X' (did you mean 'Y'?)" when absent.
  Material get(const std::string& name) const;
  /// Every material: shipped rows in table order, then user rows in insertion order.
  std::vector<Material> all() const;
  /// The materials that pass `filter`, in the order of all().
  std::vector<Material> list(const MaterialFilter& filter) const;
  /// Materials ranked by |ln(K / target)|, closest first; at most `top` of them. With a
  /// tolerance, only those within a factor (1 + tolerance) either way: |ln(K/target)| <=
  /// ln(1 + tolerance). Materials with unknown nu have no K and are skipped. Throws InputError for
  /// target <= 0, tolerance <= 0 or top == 0.
  std::vector<ElasticMatch> search_by_elastic_constant(double target_m2_s2,
                                                       std::optional<double> tolerance = std::nullopt,
                                                       std::size_t top = 10) const;

  /// Measured restitution coefficients: the shipped ones, then the user database's; of the
  /// material named `material` (its name as stored; case-insensitive) when given.
  std::vector<RestitutionRecord> restitution_measurements(
      const std::optional<std::string>& material = std::nullopt) const;
  /// The lab fluids: shipped, then the user database's.
  std::vector<FluidRecord> fluids() const;

  /// Adds one material to the user database (created on first use). Throws InputError for an
  /// invalid material or a name/alias already taken, DatabaseError when the user database cannot
  /// be written (missing directory, read-only, locked past the busy timeout, corrupt).
  void add(Material material);
  /// Adds all of `materials` in one transaction, or none. `row_labels[i]` (e.g. "file.csv row 3")
  /// prefixes the error of row i; when empty, "row i+1" is used. Returns the number added.
  std::size_t add_all(std::vector<Material> materials, const std::vector<std::string>& row_labels = {});
  /// Sets the dissipative constant A and its source on the user row named `name` (or one of its
  /// aliases), in one transaction, and returns the row as stored. The shipped rows are read-only:
  /// for a shipped material this throws InputError (add a user copy with add() instead), as it
  /// does for an unknown name or an invalid value (A < 0, empty source). DatabaseError when the
  /// user database cannot be written.
  Material set_user_damping(const std::string& name, double damping_s, const std::string& damping_source);
  /// Adds lab fluids to the user database in one transaction (all or none). InputError for an
  /// invalid row or a (name, temperature) already there.
  std::size_t add_fluids(const std::vector<FluidRecord>& fluids);
  /// Adds restitution measurements (of database materials) in one transaction. `label` prefixes
  /// the errors.
  std::size_t add_restitution_measurements(const std::vector<RestitutionRecord>& records,
                                           const std::string& label = "measurements");
  /// Reads a .csv or .json file (by extension; see docs/materials.md) and adds its rows with
  /// add_all(); a CSV with the columns of the fluids table (dynamic_viscosity_pa_s) or of the
  /// restitution table (counterpart_kind) adds fluids or measurements instead. Errors name the
  /// file, the row and the field. Returns the number added.
  std::size_t import_file(const std::string& path);

  /// The user database path, if one was given.
  const std::optional<std::string>& user_db_path() const;
  /// True when the user database file is open (it existed, or a write created it).
  bool has_user_db() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The user database path by precedence: `explicit_path` if given, else $GRAINSCALE_DB, else
/// $XDG_DATA_HOME/grainscale/materials.db, else $HOME/.local/share/grainscale/materials.db.
/// Empty when none applies (no HOME).
std::optional<std::string> default_user_db_path(const std::optional<std::string>& explicit_path = std::nullopt);
/// True when the path returned by default_user_db_path() is the XDG/HOME default, i.e. neither
/// given explicitly nor by $GRAINSCALE_DB (its directory may then be created on first write).
bool is_default_user_db_location(const std::optional<std::string>& explicit_path = std::nullopt);

}  // namespace grainscale
