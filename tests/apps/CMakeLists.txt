# CLI behaviour as users see it: exit codes and messages.
add_test(NAME cli.exit_codes COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_exit_codes.sh $<TARGET_FILE:orrery>)
set_tests_properties(cli.exit_codes PROPERTIES LABELS cli TIMEOUT 120)
