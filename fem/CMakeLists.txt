# The 3-D finite-element model (deal.II + Gmsh) arrives with the FE issue. It is built only
# when deal.II is found, so that the lumped solver and compare build and test without it.
find_package(deal.II 9.4 QUIET HINTS ${DEAL_II_DIR} $ENV{DEAL_II_DIR})
set(GEARVIB_HAVE_DEALII ${deal.II_FOUND} PARENT_SCOPE)
add_feature_info(fem deal.II_FOUND "3-D FE model with deal.II (not yet implemented)")
