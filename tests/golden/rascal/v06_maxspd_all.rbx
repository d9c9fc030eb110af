maxspd all 50
