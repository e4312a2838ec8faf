foreach(t rbf sarsa select rng qtab experiment coord)
  drl_add_unit_test(test_${t} SOURCES test_${t}.c LIBS drl_rl drl_mcar3d)
endforeach()
