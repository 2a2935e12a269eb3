int Work() { return 1; }
