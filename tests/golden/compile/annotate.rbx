# annotate.rsx:3
macro tap
# annotate.rsx:4
digout 1 on
# annotate.rsx:5
digout 1 off
end
# annotate.rsx:7
move 1 to 10
# annotate.rsx:8
tap 2
