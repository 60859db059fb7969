# ogskel-server (in progress)
