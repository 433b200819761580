// Placeholder translation unit so the layer library exists before its code lands.
