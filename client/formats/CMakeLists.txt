# ogskel_formats: being written
