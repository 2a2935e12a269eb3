int Work();
