# Ball-pushing: features/reward/preset (plain C) and the Box2D simulator.
drl_add_unit_test(test_ballpush_state SOURCES test_ballpush_state.c LIBS drl_ballpush_state)
drl_add_unit_test(test_ballpush SOURCES test_ballpush.c LIBS drl_ballpush)
