# `cmake --install` to a scratch prefix, and the Debian package's contents.
add_test(NAME packaging.install
  COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh" "${PROJECT_BINARY_DIR}"
          "${PERCH_BUILD_GUI}")
set_tests_properties(packaging.install PROPERTIES LABELS "packaging" TIMEOUT 300
                     RESOURCE_LOCK build_tree_install)
