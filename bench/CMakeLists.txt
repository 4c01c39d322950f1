# (components are added here)
