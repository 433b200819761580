# tests of the model layer are added here
