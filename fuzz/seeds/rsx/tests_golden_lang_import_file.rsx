# import "file" loads another file relative to this one, once, running its
# top-level code; its functions, macros and constants become names here.
import "import_lib/arm.inc"
print(clamp(1000), clamp(-5), REACH)
move 1 to clamp(2000)
park
print(pos(1))
