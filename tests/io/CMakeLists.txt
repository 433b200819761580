# tests of the io layer are added here
