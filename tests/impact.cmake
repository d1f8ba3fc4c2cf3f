# examples/impact against closed forms: an undamped contact returns the impact speed
# (restitution 1), a flat crush curve F0 stops the mass after m v^2 / (2 F0) and returns it at
# F0 / sqrt(m k_u); a bad argument exits non-zero with a message.
if(TARGET impact)
  add_test(NAME impact_contact_restitution_1
           COMMAND impact --mass 1000 --speed 10 --element contact --k 5e5 --csv)
  set_tests_properties(impact_contact_restitution_1 PROPERTIES
    PASS_REGULAR_EXPRESSION "restitution,(1|0\\.99999999[0-9]*|1\\.0000000[0-9]*),\n")
  # m v^2 / (2 F0) = 1000 * 100 / 4e5 = 0.25 m; F0 / sqrt(m k_u) = 2e5 / sqrt(5e9) = 2.82842712 m/s
  add_test(NAME impact_flat_crush
           COMMAND impact --mass 1000 --speed 10 --element crush --curve 0:2e5,1:2e5 --unload 5e6 --csv)
  set_tests_properties(impact_flat_crush PROPERTIES
    PASS_REGULAR_EXPRESSION "max_crush,0\\.25(0000[0-9]*)?,m\n.*rebound_velocity,2\\.8284271[0-9]*,m/s")
  add_test(NAME impact_bad_curve
           COMMAND impact --mass 1000 --speed 10 --element crush --curve 0:0,0.4:2e5,0.1:2.6e5 --unload 5e6)
  set_tests_properties(impact_bad_curve PROPERTIES WILL_FAIL TRUE)
  add_test(NAME impact_bad_element COMMAND impact --mass 1000 --speed 10 --element glue --k 1)
  set_tests_properties(impact_bad_element PROPERTIES WILL_FAIL TRUE)
endif()
