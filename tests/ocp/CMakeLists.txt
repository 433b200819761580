# tests of the ocp layer are added here
