# I13: forget no longer exists (Rascal 104 "Command not recognized.").
forget
