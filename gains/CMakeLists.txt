# Gain tables generated at build time from the controller configurations here.
