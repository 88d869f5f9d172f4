problem: craig-6.7-planar-rr
student: latex-demo
format: latex
answers:
  M: [['m_2 l_2^2 + 2 m_2 l_1 l_2 c_2 + (m_1 + m_2) l_1^2', 'm_2 l_2^2 + m_2 l_1 l_2 \cos\theta_2'],
      ['m_2 l_2^2 + m_2 l_1 l_2 \cos\theta_2', 'm_2 l_2^2']]
  V: ['-m_2 l_1 l_2 \sin\theta_2\,\dot\theta_2^2 - 2 m_2 l_1 l_2 \sin(\theta_2) \dot\theta_1 \dot\theta_2',
      'm_2 l_1 l_2 \dot\theta_1^2 \sin\theta_2']
  G: '\begin{bmatrix} m_2 l_2 g \cos(\theta_1+\theta_2) + (m_1+m_2) l_1 g \cos\theta_1 \\ m_2 l_2 g c_{12} \end{bmatrix}'
  J: '\begin{bmatrix} -l_1 s_1 - l_2 s_{12} & -l_2 s_{12} \\ l_1 c_1 + l_2 c_{12} & l_2 \cos\theta_1+\theta_2 \end{bmatrix}'
  tau: ['\sin\theta_1\theta_2', 0]
