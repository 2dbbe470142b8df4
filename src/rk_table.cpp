#include "rk_table.hpp"

#include <cstdio>  // arkode_butcher.h uses FILE without including it

#include <arkode/arkode_butcher_erk.h>

#include <string>

#include "grainscale/error.hpp"

namespace grainscale::detail {

namespace {

RkTable load(ARKODE_ERKTableID id, const char* name) {
  ARKodeButcherTable bt = ARKodeButcherTable_LoadERK(id);
  if (bt == nullptr || bt->d == nullptr || bt->stages > kRkMaxStages) {
    if (bt) ARKodeButcherTable_Free(bt);
    throw SolverError(std::string("SUNDIALS does not provide the Butcher table ") + name +
                      " with an embedding of at most " + std::to_string(kRkMaxStages) + " stages");
  }
  RkTable t;
  t.stages = bt->stages;
  t.order = bt->q;
  t.embedding_order = bt->p;
  for (int i = 0; i < t.stages; ++i) {
    t.c[i] = bt->c[i];
    t.b[i] = bt->b[i];
    t.e[i] = bt->b[i] - bt->d[i];
    for (int j = 0; j < i; ++j) {
      if (bt->A[i][j] == 0.0) continue;
      t.column[i][t.nonzero[i]] = j;
      t.value[i][t.nonzero[i]] = bt->A[i][j];
      ++t.nonzero[i];
    }
  }
  ARKodeButcherTable_Free(bt);
  return t;
}

}  // namespace

const RkTable& fehlberg_13_7_8() {
  static const RkTable table = load(ARKODE_FEHLBERG_13_7_8, "ARKODE_FEHLBERG_13_7_8");
  return table;
}

}  // namespace grainscale::detail
