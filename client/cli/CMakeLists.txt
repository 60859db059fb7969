# ogskel CLI: being written
