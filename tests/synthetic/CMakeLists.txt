ogskel_test(synthetic_tests
  SOURCES shapes_test.cpp
  LIBS ogskel_synthetic)
