# ogskel_synthetic: being written
