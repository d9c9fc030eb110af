macro inc; move 1 by 500; end
inc 0
