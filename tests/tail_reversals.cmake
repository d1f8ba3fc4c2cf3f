# examples/tail_reversals: the plain formulation, which integrates the Bouc-Wen z, changes the
# sign of the MRA's relative rate in the same tenths of a second as the closed-form reference
# (1-DoF integrated to 1.0 s, at 35 and 85 km/h; the 1-DoF extended model at 35 km/h); a bad
# argument exits non-zero.
if(TARGET tail_reversals)
  foreach(kmh 35 85)
    add_test(NAME tail_reversals_plain_matches_closed_form_${kmh}
             COMMAND tail_reversals --speed ${kmh} --method rk45 --rtol 1e-7 --check)
  endforeach()
  add_test(NAME tail_reversals_plain_matches_closed_form_extended_35
           COMMAND tail_reversals --model 2 --speed 35 --method rk45 --rtol 1e-7 --check)
  add_test(NAME tail_reversals_bad_method COMMAND tail_reversals --method euler)
  set_tests_properties(tail_reversals_bad_method PROPERTIES WILL_FAIL TRUE)
endif()
