# I12: macro definitions do not nest (Rascal 511/512).
macro outer
  macro inner; end
end
