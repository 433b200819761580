# tests of the muscle layer are added here
