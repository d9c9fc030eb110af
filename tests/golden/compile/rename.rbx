macro m_movearm
jump 3 to 200
end
macro waiting
wait 1
end
m_movearm
waiting 2
