# Statements end at a newline, `;` or `:` (Rascal's other separator);
# empty statements are allowed; inside brackets `:` is a map colon, and
# inside strings `;`, `:` and `#` are just text.
let a = 1; let b = 2
print(a + b);
let c = 3: print(c)
;;
print("x; y: z # w"); ;; : print({k: [1, 2]})
move 1 to 0: move 2 to 0 ; print(pos(1), pos(2))
