-- grainscale shipped materials database, schema version 1 (SQLite 3.40).
-- Units are SI and are part of the column names. NULL means "not known / not sourced".
-- Column meanings, category list and sourcing conventions: materials_db/README.md.

PRAGMA foreign_keys = ON;

CREATE TABLE IF NOT EXISTS meta (
    key   TEXT PRIMARY KEY,
    value TEXT
);

INSERT OR REPLACE INTO meta (key, value) VALUES ('schema_version', '1');

CREATE TABLE IF NOT EXISTS materials (
    id                     INTEGER PRIMARY KEY,
    name                   TEXT NOT NULL UNIQUE COLLATE NOCASE
                               CHECK (length(trim(name)) > 0),
    -- semicolon-separated alternative names; empty string or NULL when none.
    -- Uniqueness of aliases against all names and aliases (case-insensitive)
    -- is checked by the build/verification step, not by SQL.
    aliases                TEXT,
    category               TEXT NOT NULL
                               CHECK (category IN ('metal', 'ceramic', 'glass', 'mineral',
                                                   'polymer', 'elastomer', 'ice', 'wood', 'other')),
    youngs_modulus_pa      REAL NOT NULL CHECK (youngs_modulus_pa > 0),
    -- NULL only where truly unknown / not meaningful (e.g. orthotropic woods)
    poisson_ratio          REAL CHECK (poisson_ratio IS NULL OR (poisson_ratio > -1 AND poisson_ratio < 0.5)),
    density_kg_m3          REAL NOT NULL CHECK (density_kg_m3 > 0),
    -- viscoelastic dissipative constant A of Brilliantov et al. (1996), seconds
    damping_s              REAL CHECK (damping_s IS NULL OR damping_s >= 0),
    damping_source         TEXT,
    -- Coulomb friction coefficient (dimensionless); see friction_source for static/kinetic and pair
    friction               REAL CHECK (friction IS NULL OR friction >= 0),
    friction_source        TEXT,
    -- surface energy gamma for JKR cohesion, J/m^2
    surface_energy_j_m2    REAL CHECK (surface_energy_j_m2 IS NULL OR surface_energy_j_m2 >= 0),
    surface_energy_source  TEXT,
    -- measured normal coefficient of restitution and the conditions of that measurement
    restitution            REAL CHECK (restitution IS NULL OR (restitution > 0 AND restitution <= 1)),
    restitution_speed_m_s  REAL CHECK (restitution_speed_m_s IS NULL OR restitution_speed_m_s > 0),
    restitution_radius_m   REAL CHECK (restitution_radius_m IS NULL OR restitution_radius_m > 0),
    restitution_source     TEXT,
    -- source of youngs_modulus_pa, poisson_ratio and density_kg_m3
    source                 TEXT NOT NULL CHECK (length(trim(source)) > 0),
    notes                  TEXT,
    -- a value without a source is not allowed
    CHECK (damping_s IS NULL OR length(trim(coalesce(damping_source, ''))) > 0),
    CHECK (friction IS NULL OR length(trim(coalesce(friction_source, ''))) > 0),
    CHECK (surface_energy_j_m2 IS NULL OR length(trim(coalesce(surface_energy_source, ''))) > 0),
    CHECK (restitution IS NULL OR length(trim(coalesce(restitution_source, ''))) > 0),
    -- measurement conditions only make sense together with a restitution value
    CHECK (restitution IS NOT NULL OR (restitution_speed_m_s IS NULL AND restitution_radius_m IS NULL))
);

CREATE INDEX IF NOT EXISTS materials_category ON materials (category);
