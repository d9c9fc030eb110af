# I11: a macro calling itself (Rascal 513), found before anything runs.
macro spin; spin; end
spin
