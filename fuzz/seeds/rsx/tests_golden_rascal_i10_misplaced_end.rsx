# I10: end outside a definition (Rascal 511 "Misplaced 'end' keyword.").
end
