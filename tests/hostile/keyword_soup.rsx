if then else end while do for in to step func return macro end end try catch let const import and or not true false nil move jump to by all wait
end end ) ] } ( [ { : ; , . + - * / // % == != < <= > >= = "
