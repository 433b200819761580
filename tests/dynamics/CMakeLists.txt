# tests of the dynamics layer are added here
