# Independent finite-element reference for the press model: axisymmetric upsetting between rough
# flat rigid dies computed with CalculiX (ccx, Debian package calculix-ccx). The deck writer, the
# runner and the .dat parser live in ft_calculix_reference so that other tests can link them.
add_library(ft_calculix_reference STATIC upsetting_deck.cpp)
target_include_directories(ft_calculix_reference PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ft_calculix_reference PUBLIC forgetwin_strict)

# The deck and the parser without ccx.
forgetwin_add_test(NAME test_upsetting_deck SOURCES upsetting_deck_test.cpp
  LIBS ft_calculix_reference LABELS unit)

# Runs ccx: the closed-form checks (fast, verification); the mesh study and the committed
# reference data tests/data/calculix/*.csv (CalculixUpsettingLong, label long).
forgetwin_add_test(NAME test_calculix_upsetting SOURCES calculix_upsetting_test.cpp
  LIBS ft_calculix_reference LABELS verification)
