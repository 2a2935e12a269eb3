# DDS Security (deploy/profiles/secure.xml, deploy/security/make-certs.sh) on UDP loopback: a
# secure fleet trains; outsiders get no weights and cannot inject; an actor's certificate
# cannot publish weights (~90 s). Skipped (77) without the security plugins.
add_test(NAME secure_fleet
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/secure_fleet.sh ${CMAKE_BINARY_DIR})
set_tests_properties(secure_fleet PROPERTIES LABELS "integration;security" SKIP_RETURN_CODE 77
                     TIMEOUT 300 RUN_SERIAL TRUE)
