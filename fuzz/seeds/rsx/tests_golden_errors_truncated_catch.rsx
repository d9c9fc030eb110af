# rsx: check
# The file ends inside a catch handler nested in a function: one error.
func safe(l)
  try
    return l[5]
  catch e
    print(e)
